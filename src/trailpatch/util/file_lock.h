// An exclusive advisory lock on a file (flock), held for the object's lifetime: processes that
// share a folder (shards of one experiment) take turns at a step only one of them may do.
#pragma once

#include <string>

namespace trailpatch {

class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& lock_path);  // Blocks until held; throws Error.
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace trailpatch
