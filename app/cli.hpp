#pragma once
// The `balloon` command line (CLI11, in app/cli.cpp only: it costs seconds of compile time per
// translation unit). Parses options into the structs of app/commands.hpp and calls the commands;
// every subcommand, option, default and exit code is in docs/commands.md.

namespace bc {

// Parses argv and runs the subcommand; returns the process exit code.
int run_cli(int argc, char** argv);

}  // namespace bc
