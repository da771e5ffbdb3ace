// balloon: the command-line entry point. Thin: parsing lives in app/cli.cpp.
#include "app/cli.hpp"

int main(int argc, char** argv) { return bc::run_cli(argc, argv); }
