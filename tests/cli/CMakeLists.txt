# The engineer's CLI commands, called in-process.
veinlight_add_gtest(cli_test
    SOURCES support_bundle_test.cpp tar_gz_writer_test.cpp
    LIBS veinlight_cli ZLIB::ZLIB)
