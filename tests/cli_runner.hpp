// Runs the quadsim executable for the end-to-end tests of bad input and faults:
// in a folder of its own, to completion or in the background to be signalled, and
// with a snapshot of the folder to show that nothing in it was created or changed.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace quadsim::test {

namespace fs = std::filesystem;

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

inline void write_file(const fs::path& path, const std::string& contents) {
  std::ofstream(path, std::ios::binary) << contents;
}

/// How a quadsim process ended.
struct Outcome {
  int exit_code = -1;    // -1 when it ended by a signal
  int signal = 0;        // the signal that ended it, else 0
  std::string out;
  std::string err;
};

/// A quadsim process started in `folder` with stdout and stderr going to files
/// beside it (not in it, so that they are not part of the folder's snapshot).
class QuadsimProcess {
 public:
  QuadsimProcess(const fs::path& folder, const std::vector<std::string>& args)
      : out_(folder.string() + ".stdout"), err_(folder.string() + ".stderr") {
    std::vector<std::string> words{QUADSIM_BINARY};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& word : words) argv.push_back(word.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      // In the child: only async-signal-safe calls until exec.
      const int in = ::open("/dev/null", O_RDONLY);
      const int out = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (in < 0 || out < 0 || err < 0 || ::chdir(folder.c_str()) != 0) ::_exit(126);
      ::dup2(in, 0);
      ::dup2(out, 1);
      ::dup2(err, 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  QuadsimProcess(const QuadsimProcess&) = delete;
  QuadsimProcess& operator=(const QuadsimProcess&) = delete;
  ~QuadsimProcess() {
    if (pid_ > 0 && !waited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  [[nodiscard]] pid_t pid() const { return pid_; }
  void send(int signal) const { ::kill(pid_, signal); }

  Outcome wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    waited_ = true;
    Outcome outcome;
    if (WIFEXITED(status)) outcome.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) outcome.signal = WTERMSIG(status);
    outcome.out = read_file(out_);
    outcome.err = read_file(err_);
    return outcome;
  }

 private:
  std::string out_;
  std::string err_;
  pid_t pid_ = -1;
  bool waited_ = false;
};

/// Runs `quadsim ARGS...` in `folder` to completion.
inline Outcome run_quadsim(const fs::path& folder, const std::vector<std::string>& args) {
  QuadsimProcess process(folder, args);
  return process.wait();
}

/// Every entry below `folder`, by relative path, with its type and contents.
using Snapshot = std::map<std::string, std::string>;

inline Snapshot snapshot(const fs::path& folder) {
  Snapshot entries;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(folder)) {
    const std::string name = fs::relative(entry.path(), folder).string();
    if (entry.is_directory()) {
      entries[name] = "folder";
    } else if (entry.is_regular_file()) {
      entries[name] = "file: " + read_file(entry.path());
    } else {
      entries[name] = "other";
    }
  }
  return entries;
}

/// Names of the entries directly in `folder`, sorted.
inline std::vector<std::string> entry_names(const fs::path& folder) {
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// Polls `condition` every 10 ms for up to `timeout`; true once it holds.
template <class Condition>
bool eventually(Condition&& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return condition();
}

/// A fresh folder per test, quadsim_<pid>_<suite>_<test> under the temporary
/// directory (parameterised names made file-safe), removed with its captured
/// output. The pid: other checkouts on the machine run the same tests at once.
class ScratchFolder {
 public:
  ScratchFolder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("quadsim_") + std::to_string(::getpid()) + "_" +
                       info->test_suite_name() + "_" + info->name();
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
    }
    path_ = fs::temp_directory_path() / name;
    remove();
    fs::create_directories(path_);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  ~ScratchFolder() { remove(); }

  [[nodiscard]] const fs::path& path() const { return path_; }
  [[nodiscard]] fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  void remove() const {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
    fs::remove(path_.string() + ".stdout", ignored);
    fs::remove(path_.string() + ".stderr", ignored);
  }

  fs::path path_;
};

}  // namespace quadsim::test
