veinlight_add_gtest(config_test
    SOURCES config_loader_test.cpp
    LIBS veinlight_core)
