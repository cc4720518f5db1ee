// The report file (core/render/report.cpp): written through a temporary that is unique
// per process and per call, so that threads writing one path never share a temporary.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "core/render/report.h"

using namespace lancer;

TEST_CASE("Report.ConcurrentWritesToOnePath") {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("lancer-report-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string path = (dir / "X.report.json").string();
  std::vector<std::string> failures(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      nlohmann::ordered_json json = {{"writer", t}, {"padding", std::string(1 << 16, 'x')}};
      try {
        for (int i = 0; i < 50; ++i) writeJsonFile(json, path);
      } catch (const std::exception& e) {
        failures[size_t(t)] = e.what();
      }
    });
  for (std::thread& t : threads) t.join();
  for (const std::string& f : failures) CHECK(f == "");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  CHECK(names == std::vector<std::string>{"X.report.json"});  // no temporary left
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  auto json = nlohmann::ordered_json::parse(text.str());  // complete: one writer's whole file
  CHECK(json["padding"].get<std::string>().size() == size_t(1 << 16));
  fs::remove_all(dir);
}
