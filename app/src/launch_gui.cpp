#include "launch_gui.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "gui_commands.h"
#include "palpate/core/error.h"
#include "palpate/core/program_paths.h"

extern char** environ;

namespace palpate::app {

namespace {
namespace fs = std::filesystem;
constexpr const char* kGuiPartName = "palpate-gui";
}  // namespace

bool wantsGuiPart(int argc, char** argv) {
  if (argc < 2) return true;
  for (const GuiCommand& c : kGuiCommands) {
    if (std::strcmp(argv[1], c.name) == 0) return true;
  }
  return false;
}

std::string guiPartPath() {
  const std::vector<fs::path> candidates =
      installedOrBeside(PALPATE_INSTALL_LIBEXECDIR, kGuiPartName);
  if (candidates.empty()) throw Error("cannot read /proc/self/exe to find palpate-gui");
  for (const fs::path& p : candidates) {
    if (access(p.c_str(), X_OK) == 0) return p.string();
  }
  throw Error("the commands that draw (gui, render, figures) are in " + std::string(kGuiPartName) +
              ", which is neither at " + candidates[0].string() + " nor at " +
              candidates[1].string() +
              "; reinstall Palpate, or build the palpate-gui target (a build with "
              "PALPATE_BUILD_GUI=OFF has none)");
}

int execGuiPart(int argc, char** argv) {
  (void)argc;
  try {
    const std::string path = guiPartPath();
    execv(path.c_str(), argv);
    std::cerr << "palpate: cannot start " << path << ": " << std::strerror(errno) << "\n";
  } catch (const Error& e) {
    std::cerr << "palpate: " << e.what() << "\n";
  }
  return 3;
}

int runGuiPart(const std::vector<std::string>& args, std::string& out) {
  const std::string path = guiPartPath();
  std::vector<char*> argv{const_cast<char*>(path.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) throw Error(std::string("cannot make a pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, path.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw Error("cannot start " + path + ": " + std::strerror(rc));
  }
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) != 0;) {
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
    } else if (errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace palpate::app
