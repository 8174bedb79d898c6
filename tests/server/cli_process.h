// Test helper: the real `pmf` binary (PMF_CLIENT_BINARY) run through the
// shell, its output and exit code captured.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>
#include <vector>

namespace pmf::server::testing {

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// `pmf ARGS` through the shell; arguments are quoted with single quotes.
inline CliRun Pmf(const std::vector<std::string>& args) {
  std::string command = PMF_CLIENT_BINARY;
  for (const std::string& arg : args) command += " '" + arg + "'";
  command += " 2>&1";
  CliRun run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char chunk[4096];
  std::size_t n;
  while ((n = std::fread(chunk, 1, sizeof(chunk), pipe)) > 0) run.output.append(chunk, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return run;
}

}  // namespace pmf::server::testing
