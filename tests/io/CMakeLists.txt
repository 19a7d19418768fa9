veinlight_add_gtest(io_test
    SOURCES calib_file_test.cpp capture_dir_test.cpp
    LIBS veinlight_hal)
