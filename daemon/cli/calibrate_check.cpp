// calibrate_check.cpp - `veinlight calibrate check CAPTURE`.
#include "daemon/cli/commands.h"

namespace vl::cli {

int runCalibrateCheck(int /*argc*/, char** /*argv*/) {
    return fail("calibrate check", Error::failed("not implemented yet"));
}

} // namespace vl::cli
