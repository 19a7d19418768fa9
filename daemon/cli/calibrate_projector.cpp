// calibrate_projector.cpp - `veinlight calibrate projector CALIB --out FILE`.
#include "daemon/cli/commands.h"

namespace vl::cli {

int runCalibrateProjector(int /*argc*/, char** /*argv*/) {
    return fail("calibrate projector", Error::failed("not implemented yet"));
}

} // namespace vl::cli
