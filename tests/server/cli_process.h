// Test helper: a real binary (the `pmf` CLI: PMF_CLIENT_BINARY) run through
// the shell, its output and exit code captured.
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

// `BINARY ARGS` through the shell; arguments are quoted with single quotes.
// `with_stderr` = false keeps only stdout (stderr is dropped). Standard
// input is /dev/null, as from a script: nothing a test runs waits for a key.
inline CliRun RunProgram(const std::string& binary, const std::vector<std::string>& args,
                         bool with_stderr = true) {
  std::string command = binary;
  for (const std::string& arg : args) command += " '" + arg + "'";
  command += with_stderr ? " </dev/null 2>&1" : " </dev/null 2>/dev/null";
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

#ifdef PMF_CLIENT_BINARY
// `pmf ARGS`, stdout and stderr together.
inline CliRun Pmf(const std::vector<std::string>& args) {
  return RunProgram(PMF_CLIENT_BINARY, args);
}
#endif

}  // namespace pmf::server::testing
