veinlight_add_gtest(io_test
    SOURCES calib_file_test.cpp capture_dir_test.cpp png_chunks_test.cpp yaml_file_test.cpp
    LIBS veinlight_hal)

# Every file the device reads, cut short and with bytes overwritten (also under ASan in CI).
veinlight_add_gtest(damaged_file_test
    SOURCES damaged_file_test.cpp
    LIBS veinlight_core)
