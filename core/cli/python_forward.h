// Subcommands written in Python (`lancer batch` is lancer.batch on Dask): the C++ command
// line hands them to the interpreter of the install it belongs to.
#pragma once
#include <string>

namespace lancer {

// The interpreter, first found of:
//   1. $LANCER_PYTHON (the wheel's `lancer` entry point sets it to its own interpreter);
//   2. python3 beside this executable (an install into a venv's bin/);
//   3. the interpreter recorded when this build was configured (LANCER_PYTHON in CMake:
//      the repository's .venv, which `make` fills);
//   4. python3 on PATH.
std::string findPython();

// Replaces this process with `PYTHON -m module ARGS...` (args: what followed the
// subcommand). In a build tree (bin/../python/lancer exists) that folder goes first on
// PYTHONPATH, so the interpreter imports this build's module. Returns only on failure,
// with the exit status after printing one line.
int runPythonModule(const std::string& module, int argc, char** argv);

}  // namespace lancer
