// Runs one of our command-line tools as a user would, for the CLI tests: exit code and output.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

#include <catch2/catch.hpp>

namespace kdt::test {

struct ToolRun {
  int exit_code;       // -1 if the tool did not exit normally
  std::string output;  // stdout and stderr
};

inline ToolRun run_tool(const std::string& executable, const std::string& args) {
  const std::string command = executable + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string output;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

}  // namespace kdt::test
