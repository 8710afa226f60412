// hitflux-fri-stop-check CLIENT [ARGS...]: starts the FRI client with no
// robot sending, waits until it prints that it listens plus 200 ms, sends
// SIGTERM (and, in a second run, SIGINT) and measures the time until the
// process has exited. Fails unless it exits with status 0 within 100 ms.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

int run_once(char** argv, int signal_number, const char* name) {
  int out[2];
  if (pipe(out) != 0) return 1;
  const pid_t pid = fork();
  if (pid < 0) return 1;
  if (pid == 0) {
    dup2(out[1], 1);
    close(out[0]);
    close(out[1]);
    execv(argv[0], argv);
    std::perror("execv");
    _exit(127);
  }
  close(out[1]);
  std::string text;
  char buffer[512];
  const Clock::time_point started = Clock::now();
  while (text.find("listening on port") == std::string::npos) {
    const ssize_t n = read(out[0], buffer, sizeof(buffer));
    if (n <= 0 || Clock::now() - started > std::chrono::seconds(60)) {
      std::fprintf(stderr, "%s: the client never said it listens:\n%s\n", name, text.c_str());
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
      return 1;
    }
    text.append(buffer, static_cast<std::size_t>(n));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const Clock::time_point sent = Clock::now();
  kill(pid, signal_number);
  int status = 0;
  pid_t done = 0;
  while ((done = waitpid(pid, &status, WNOHANG)) == 0) {
    if (Clock::now() - sent > std::chrono::seconds(5)) break;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    std::fprintf(stderr, "%s: still running 5 s after the signal (killed)\n", name);
    return 1;
  }
  while (read(out[0], buffer, sizeof(buffer)) > 0) {
  }
  close(out[0]);
  const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::printf("%s: exited %s %.1f ms after the signal\n", name,
              clean ? "with status 0" : "abnormally", ms);
  return clean && ms < 100.0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CLIENT [ARGS...]\n", argv[0]);
    return 2;
  }
  const int term = run_once(argv + 1, SIGTERM, "SIGTERM");
  const int interrupt = run_once(argv + 1, SIGINT, "SIGINT");
  return term != 0 || interrupt != 0 ? 1 : 0;
}
