#include "malha/io/run_directory.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "malha/io/mesh_io.hpp"
#include "malha/topology/error.hpp"

namespace malha::io {

namespace fs = std::filesystem;

namespace {
constexpr const char* kLock = ".malha-lock";
constexpr const char* kManifest = ".malha-manifest";
constexpr const char* kManifestHeader = "# files written by a malha run; malha simulate --overwrite removes exactly these";

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

bool is_run_file_name(const std::string& name) {
  if (name == "summary.json" || name == "energy.csv" || name == "steps.csv" || name == "frames.csv" ||
      name == "checkpoint.json")
    return true;
  // frame_ + at least five digits + .obj or .off
  if (name.rfind("frame_", 0) != 0 || !(ends_with(name, ".obj") || ends_with(name, ".off"))) return false;
  const std::string digits = name.substr(6, name.size() - 10);
  return digits.size() >= 5 && digits.find_first_not_of("0123456789") == std::string::npos;
}

RunDirectory::RunDirectory(std::string dir, bool overwrite, bool resume) : dir_(std::move(dir)) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir_, ec)) && !fs::is_directory(dir_, ec))
    throw Error(dir_ + ": exists and is not a directory");
  fs::create_directories(dir_, ec);
  if (ec) throw Error(dir_ + ": cannot create directory: " + ec.message());
  // The lock first: nothing is looked at, let alone removed, while another run writes here.
  // It is the directory's own flock: deleting a lock file (by hand, or an --overwrite whose
  // manifest was edited to list it) cannot release it.
  lock_fd_ = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd_ < 0) throw Error(dir_ + ": cannot lock: " + std::strerror(errno));
  const std::string pid_file = (fs::path(dir_) / kLock).string();
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    std::string pid;
    std::ifstream in(pid_file);
    std::getline(in, pid);
    if (pid.empty() || pid.size() > 20 || pid.find_first_not_of("0123456789") != std::string::npos) pid = "unknown";
    throw Error(dir_ + ": another malha run (process " + pid + ") is writing into this directory");
  }
  // From here a throw must release the lock (a constructor that throws runs no destructor).
  try {
    prepare(pid_file, overwrite, resume);
  } catch (...) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw;
  }
}

void RunDirectory::prepare(const std::string& pid_file, bool overwrite, bool resume) {
  std::error_code ec;
  struct stat locked {};
  if (::fstat(lock_fd_, &locked) != 0) throw Error(dir_ + ": cannot lock: " + std::strerror(errno));
  device_ = static_cast<unsigned long long>(locked.st_dev);
  inode_ = static_cast<unsigned long long>(locked.st_ino);
  {
    const int fd = ::open(pid_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0666);
    const std::string me = std::to_string(::getpid());
    const bool ok = fd >= 0 && ::write(fd, me.data(), me.size()) == static_cast<ssize_t>(me.size());
    if (fd >= 0) ::close(fd);
    if (!ok) throw Error(dir_ + ": cannot write " + pid_file + ": " + std::strerror(errno));
  }

  std::set<std::string> earlier;
  {
    std::ifstream in(fs::path(dir_) / kManifest);
    std::string line;
    while (std::getline(in, line))
      if (!line.empty() && line[0] != '#' && line.find('/') == std::string::npos && line != "." && line != ".." && line != kLock &&
          line != kManifest)
        earlier.insert(line);
  }
  if (resume) {  // the earlier run's files are this run's: keep listing onto its manifest
    written_ = earlier;
    return;
  }
  bool empty = true;
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    if (name != kLock && name != kManifest) empty = false;
  }
  if (empty) return;
  if (!overwrite) throw Error(dir_ + ": directory is not empty (pass --overwrite to replace an earlier run)");
  // Only after the new run has built its problem (the caller's order): remove what the earlier
  // run listed, and the temporaries a killed run left; keep everything else.
  for (const std::string& name : earlier) {
    const fs::path p = fs::path(dir_) / name;
    if (fs::is_regular_file(fs::symlink_status(p, ec))) fs::remove(p, ec);
  }
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    if (ends_with(name, ".tmp-malha") && fs::is_regular_file(e.symlink_status(ec))) fs::remove(e.path(), ec);
  }
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    if (is_run_file_name(name))
      throw Error(e.path().string() + ": is not a file of an earlier malha run (not in its " + kManifest +
                  "): refusing to replace it; move it or choose another directory");
  }
  fs::remove(fs::path(dir_) / kManifest, ec);
}

RunDirectory::~RunDirectory() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock; the pid file stays
}

void RunDirectory::check_in_place() const {
  struct stat now {};
  if (::stat(dir_.c_str(), &now) != 0 || static_cast<unsigned long long>(now.st_dev) != device_ ||
      static_cast<unsigned long long>(now.st_ino) != inode_)
    throw Error(dir_ + ": the run directory was moved, removed or replaced while this run wrote into it; the run "
                "stops here (what it wrote is in the directory it started in, wherever that is now)");
}

std::string RunDirectory::file(const std::string& name) {
  check_in_place();
  // Listed before it is written, one appended line per file: a killed run's manifest still
  // names everything it left (a torn last line names nothing that exists).
  if (written_.insert(name).second) {
    const fs::path manifest = fs::path(dir_) / kManifest;
    std::error_code ec;
    const bool fresh = !fs::exists(manifest, ec);
    io::append_to_file(manifest.string(), (fresh ? std::string(kManifestHeader) + "\n" : "") + name + "\n");
  }
  return (fs::path(dir_) / name).string();
}

}  // namespace malha::io
