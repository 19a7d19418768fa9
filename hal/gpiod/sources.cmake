# libgpiod backend (gpio.backend = "gpiod"): libgpiod 1.6's C API.
list(APPEND VL_HAL_SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/gpiod_gpio.cpp
    ${CMAKE_CURRENT_LIST_DIR}/gpio_chip_list.cpp)
list(APPEND VL_HAL_LIBS PkgConfig::GPIOD)
