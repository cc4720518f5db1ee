// Subcommands written in Python (`lancer batch` is lancer.batch on Dask): the C++ command
// line hands them to the interpreter of the install it belongs to.
#pragma once
#include <string>

namespace lancer {

// The interpreter, first found of:
//   1. $LANCER_PYTHON (the wheel's `lancer` entry point sets it to its own interpreter);
//   2. for the executable of an installed wheel (PREFIX/lib/pythonX.Y/site-packages/lancer/
//      bin/lancer), PREFIX/bin/pythonX.Y;
//   3. python3 beside this executable;
//   4. the interpreter recorded when this build was configured (LANCER_PYTHON in CMake:
//      the repository's .venv, which `make` fills; empty in a wheel);
//   5. python3 on PATH.
std::string findPython();

// The module of a subcommand written in Python ("batch": "lancer.batch"), or null.
const char* pythonSubcommandModule(const std::string& subcommand);

// Replaces this process with `PYTHON -m module ARGS...` (args: what followed the
// subcommand). In a build tree (bin/../python/lancer exists) that folder goes first on
// PYTHONPATH, so the interpreter imports this build's module. Returns only on failure,
// with the exit status after printing one line.
int runPythonModule(const std::string& module, int argc, char** argv);

}  // namespace lancer
