#pragma once

// Child processes of the study tests: the palpate binary started with arguments, killed and waited
// for, as an operator's shell would.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <utility>
#include <vector>

extern char** environ;

namespace palpate::study::testing {

// Starts `program` (found on PATH when it has no slash) with `args`, its standard output and
// error to `output`. Returns its pid, -1 when it could not start.
inline pid_t spawnProgram(const std::string& program, const std::vector<std::string>& args,
                          const std::string& output) {
  std::vector<std::string> all{program};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Starts the palpate binary with `args`, output to /dev/null. Returns its pid.
inline pid_t spawnPalpate(const std::vector<std::string>& args, const std::string& output = "/dev/null") {
  return spawnProgram(PALPATE_BINARY, args, output);
}

inline int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs the palpate binary to its end: (exit code, wall time in ms); code -1 when it could not be
// started or did not exit normally.
inline std::pair<int, double> timedRun(const std::vector<std::string>& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = spawnPalpate(args);
  const int code = pid > 0 ? waitExit(pid) : -1;
  return {code,
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()};
}

}  // namespace palpate::study::testing
