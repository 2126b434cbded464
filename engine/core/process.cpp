#include "engine/core/process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

extern char** environ;

namespace saccade {

Result<pid_t> Spawn(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path) {
  if (argv.empty()) return Status::InvalidArgument("no program to run");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  if (!out_path.empty()) posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!err_path.empty()) posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // The child starts with default signal handling, whatever this process set.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t all, none;
  sigfillset(&all);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = argv[0].find('/') == std::string::npos ? posix_spawnp(&pid, args[0], &fa, &attr, args.data(), environ)
                                                        : posix_spawn(&pid, args[0], &fa, &attr, args.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return Status::Failure("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

ExitStatus Wait(pid_t pid, const std::function<void()>& on_interrupt) {
  ExitStatus e;
  int status = 0;
  for (;;) {
    if (waitpid(pid, &status, 0) == pid) break;
    if (errno != EINTR) return e;
    if (on_interrupt) on_interrupt();
  }
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) e.signal = WTERMSIG(status), e.code = 128 + e.signal;
  return e;
}

namespace {
std::string SlurpAndRemove(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  std::remove(path.c_str());
  return ss.str();
}
}  // namespace

Result<Captured> RunCapture(const std::vector<std::string>& argv) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  std::string out_t = dir + "/saccade-run-XXXXXX", err_t = dir + "/saccade-run-XXXXXX";
  const int of = mkstemp(out_t.data()), ef = mkstemp(err_t.data());
  if (of < 0 || ef < 0) return Status::IoError("cannot create a temporary file in " + dir);
  close(of), close(ef);
  auto pid = Spawn(argv, out_t, err_t);
  if (!pid.ok()) {
    std::remove(out_t.c_str()), std::remove(err_t.c_str());
    return pid.status();
  }
  Captured c;
  c.exit_code = Wait(*pid).code;
  c.out = SlurpAndRemove(out_t);
  c.err = SlurpAndRemove(err_t);
  return c;
}

std::string HostName() {
  char h[256] = {};
  gethostname(h, sizeof h - 1);
  return h;
}

}  // namespace saccade
