#include "core/cli/python_forward.h"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <vector>

namespace lancer {

namespace fs = std::filesystem;

namespace {

fs::path executableDir() {
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : self.parent_path();
}

bool isExecutable(const fs::path& p) {
  return !p.empty() && ::access(p.c_str(), X_OK) == 0;
}

// Inside an installed package (PREFIX/lib/pythonX.Y/site-packages/lancer/bin/lancer): the
// interpreter of that prefix, PREFIX/bin/pythonX.Y.
fs::path interpreterOfInstall(const fs::path& dir) {
  if (dir.filename() != "bin" || dir.parent_path().filename() != "lancer") return {};
  fs::path site = dir.parent_path().parent_path(), version = site.parent_path();
  if (site.filename() != "site-packages" || version.filename().string().rfind("python", 0) != 0) return {};
  return version.parent_path().parent_path() / "bin" / version.filename();
}

}  // namespace

std::string findPython() {
  if (const char* env = std::getenv("LANCER_PYTHON"); env && *env) return env;
  const fs::path dir = executableDir();
  if (fs::path installed = interpreterOfInstall(dir); isExecutable(installed)) return installed.string();
  if (fs::path beside = dir / "python3"; isExecutable(beside)) return beside.string();
  const std::string configured = LANCER_CONFIGURED_PYTHON;  // empty in a wheel
  if (!configured.empty() && isExecutable(configured)) return configured;
  return "python3";
}

const char* pythonSubcommandModule(const std::string& subcommand) {
  static const std::map<std::string, const char*> modules{{"batch", "lancer.batch"}};
  auto it = modules.find(subcommand);
  return it == modules.end() ? nullptr : it->second;
}

int runPythonModule(const std::string& module, int argc, char** argv) {
  const std::string python = findPython();
  fs::path buildPython = executableDir().parent_path() / "python";
  std::error_code ec;
  if (fs::exists(buildPython / "lancer" / "__init__.py", ec)) {
    std::string path = buildPython.string();
    if (const char* old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
    ::setenv("PYTHONPATH", path.c_str(), 1);
  }
  std::vector<char*> args{const_cast<char*>(python.c_str()), const_cast<char*>("-m"),
                          const_cast<char*>(module.c_str())};
  for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execvp(python.c_str(), args.data());  // returns only on failure
  std::cerr << "lancer: cannot run " << python << " for " << module << ": " << std::strerror(errno)
            << " (set LANCER_PYTHON to a Python with lancer and dask installed)\n";
  return 1;
}

}  // namespace lancer
