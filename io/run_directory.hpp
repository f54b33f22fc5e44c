#pragma once
// The output directory of a run: nothing a user has there is lost, and two runs never write
// into one directory at once.
//  - The directory itself is locked (flock on it, not on a file in it that could be deleted)
//    for the whole run; a second run into the same directory is refused with the first one's
//    process id, which `DIR/.malha-lock` records for that message.
//  - Every file the run writes is listed in `DIR/.malha-manifest`; `--overwrite` removes
//    exactly the files an earlier run listed there (and temporaries a killed run left behind),
//    never a user's file, however it is named. A file of someone else's where this run would
//    write is refused, not replaced.
#include <set>
#include <string>

namespace malha::io {

class RunDirectory {
 public:
  /// Creates `dir` if needed, locks it and clears the earlier run's files when `overwrite`;
  /// `resume` continues the earlier run in it instead (its files and manifest stay).
  /// Throws Error (exit 2) when the directory cannot be used: not a directory, locked by a
  /// running process, not empty without `overwrite`, or holding a file that is not Malha's
  /// under a name this run writes.
  RunDirectory(std::string dir, bool overwrite, bool resume = false);
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  /// The path of `name` in the directory, recorded in the manifest before anything is written.
  /// Checks first that the path still names the directory this run locked (check_in_place).
  std::string file(const std::string& name);
  /// Throws Error when the directory's path no longer names the directory this run locked (it
  /// was moved or replaced mid-run): the run's files go on by path, so they would land in
  /// another directory, beside another run's, and the lock would not cover them.
  void check_in_place() const;

 private:
  /// The rest of the constructor, the lock held: the pid file, and the earlier run's files.
  void prepare(const std::string& pid_file, bool overwrite, bool resume);
  std::string dir_;
  int lock_fd_ = -1;  // the directory, flocked
  unsigned long long device_ = 0, inode_ = 0;  // what lock_fd_ is, to compare the path against
  std::set<std::string> written_;
};

/// Whether `name` is one Malha's runs write: frame_NNNNN.obj / .off, summary.json, energy.csv.
bool is_run_file_name(const std::string& name);

}  // namespace malha::io
