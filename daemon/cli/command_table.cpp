// command_table.cpp - the list of `veinlight` subcommands. Add a command by writing
// <name>_command.cpp with an `int run<Name>(int, char**)` and adding one line here.
#include <array>

#include "daemon/cli/commands.h"

namespace vl::cli {

int runSimulate(int argc, char** argv);
int runProcess(int argc, char** argv);
int runCalibrate(int argc, char** argv);
int runListDevices(int argc, char** argv);
int runStatus(int argc, char** argv);
int runSupportBundle(int argc, char** argv);

namespace {
// In the order a developer meets them: data in, processing, calibration, devices, the running
// service.
constexpr std::array kCommands{
    Command{"simulate", "render a simulated capture directory with ground truth", runSimulate},
    Command{"process", "run the pipeline on a capture directory (skin.ply, ...)", runProcess},
    Command{"calibrate", "calibrate cameras and projector, or check a calibration", runCalibrate},
    Command{"list-devices", "list cameras, GPIO lines and displays as the config names them",
            runListDevices},
    Command{"status", "print the running daemon's mode, rates and faults", runStatus},
    Command{"support-bundle",
            "write logs, status, config, calibration, versions, frames to a .tar.gz",
            runSupportBundle},
};
} // namespace

std::span<const Command> commands() {
    return kCommands;
}

} // namespace vl::cli
