#include "trailpatch/annotation/editor.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "trailpatch/util/error.h"

namespace trailpatch {

AnnotationEditor::AnnotationEditor(AnnotationFile file) : file_(std::move(file)) {
  std::sort(file_.footsteps.begin(), file_.footsteps.end(),
            [](const Footstep& a, const Footstep& b) { return a.id < b.id; });
  next_id_ = file_.MaxId() + 1;
}

void AnnotationEditor::Set(int id, const std::optional<Footstep>& value) {
  auto& v = file_.footsteps;
  auto it = std::lower_bound(v.begin(), v.end(), id,
                             [](const Footstep& f, int i) { return f.id < i; });
  const bool present = it != v.end() && it->id == id;
  if (value) {
    if (present) *it = *value;
    else v.insert(it, *value);
  } else if (present) {
    v.erase(it);
  }
  ++revision_;
}

void AnnotationEditor::Push(Edit edit) {
  Set(edit.id, edit.after);
  undo_.push_back(std::move(edit));
  redo_.clear();
}

int AnnotationEditor::Add(Footstep footstep) {
  footstep.id = next_id_++;
  const int id = footstep.id;
  Push({"add", id, std::nullopt, std::move(footstep)});
  return id;
}

bool AnnotationEditor::Move(int id, const Eigen::Vector2d& pixel) {
  const Footstep* f = Find(id);
  if (!f || f->pixel == pixel) return false;
  Footstep after = *f;
  after.pixel = pixel;
  Push({"move", id, *f, std::move(after)});
  return true;
}

bool AnnotationEditor::Remove(int id) {
  const Footstep* f = Find(id);
  if (!f) return false;
  Push({"delete", id, *f, std::nullopt});
  return true;
}

bool AnnotationEditor::Replace(const Footstep& footstep, const std::string& label) {
  const Footstep* f = Find(footstep.id);
  if (!f || *f == footstep) return false;
  Push({label, footstep.id, *f, footstep});
  return true;
}

bool AnnotationEditor::Undo() {
  if (undo_.empty()) return false;
  Edit e = std::move(undo_.back());
  undo_.pop_back();
  Set(e.id, e.before);
  redo_.push_back(std::move(e));
  return true;
}

bool AnnotationEditor::Redo() {
  if (redo_.empty()) return false;
  Edit e = std::move(redo_.back());
  redo_.pop_back();
  Set(e.id, e.after);
  undo_.push_back(std::move(e));
  return true;
}

std::vector<const Footstep*> AnnotationEditor::OnFrame(long long frame) const {
  std::vector<const Footstep*> out;
  for (const auto& f : file_.footsteps)
    if (f.frame == frame) out.push_back(&f);
  return out;
}

int AnnotationEditor::NearestOnFrame(long long frame, const Eigen::Vector2d& pixel,
                                     double max_distance_px) const {
  int best = 0;
  double best_d = max_distance_px;
  for (const auto& f : file_.footsteps) {
    if (f.frame != frame) continue;
    const double d = (f.pixel - pixel).norm();
    if (d <= best_d) {
      best_d = d;
      best = f.id;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------

bool SessionOptions::Check(std::string* why) const {
  if (!clock) {
    if (why) *why = "clock must be set";
    return false;
  }
  return true;
}

std::unique_ptr<AnnotationSession> AnnotationSession::Open(const std::string& path,
                                                           const std::string& recording_path,
                                                           const std::string& recording_hash,
                                                           const SessionOptions& options) {
  ThrowIfInvalid(options, "session options", path);
  std::unique_ptr<AnnotationSession> s(new AnnotationSession());
  s->path_ = path;
  s->options_ = options;
  if (options.lock) {
    // The lock first: a second annotator must not even read a file the first one is changing.
    // The lock file is removed when a session ends, so after locking check that the path still
    // names the file we locked (another session may have unlinked it meanwhile) and retry if not.
    s->lock_path_ = path + ".lock";
    for (int attempt = 0; attempt < 5 && s->lock_fd_ < 0; ++attempt) {
      const int fd = ::open(s->lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd < 0)
        ThrowError(s->lock_path_, std::string("cannot create lock file: ") + std::strerror(errno));
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd);
        s->lock_path_.clear();  // Not ours to remove.
        ThrowError(path, "is open in another annotation session (" + path + ".lock is locked)");
      }
      struct stat held {}, named {};
      if (::fstat(fd, &held) == 0 && ::stat(s->lock_path_.c_str(), &named) == 0 &&
          held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
        s->lock_fd_ = fd;
      } else {
        ::close(fd);
      }
    }
    if (s->lock_fd_ < 0) {
      s->lock_path_.clear();
      ThrowError(path, "cannot lock " + path + ".lock (it keeps being replaced)");
    }
  }
  std::error_code ec;
  s->existed_ = std::filesystem::exists(path, ec);
  if (s->existed_) {
    s->editor_ = AnnotationEditor(LoadAnnotationFile(path));  // Throws; nothing was written.
  } else {
    AnnotationFile a;
    a.recording.path = RecordingPathForFile(path, recording_path);
    a.recording.content_hash = recording_hash;
    a.annotator = options.annotator;
    a.created = a.modified = options.clock();
    s->editor_ = AnnotationEditor(std::move(a));
  }
  s->saved_revision_ = s->editor_.revision();
  return s;
}

AnnotationSession::~AnnotationSession() {
  if (lock_fd_ >= 0) {
    ::unlink(lock_path_.c_str());  // Unlink while still holding the lock, then release it.
    ::close(lock_fd_);
  }
}

void AnnotationSession::Save() {
  editor_.SetModified(options_.clock());
  const uint64_t revision = editor_.revision();
  SaveAnnotationFile(path_, editor_.file());
  saved_revision_ = revision;
  ++saves_;
}

bool AnnotationSession::AfterEdit(bool changed) {
  if (changed) Save();
  return changed;
}

int AnnotationSession::Add(const Footstep& footstep) {
  const int id = editor_.Add(footstep);
  Save();
  return id;
}
bool AnnotationSession::Move(int id, const Eigen::Vector2d& pixel) {
  return AfterEdit(editor_.Move(id, pixel));
}
bool AnnotationSession::Remove(int id) { return AfterEdit(editor_.Remove(id)); }
bool AnnotationSession::Replace(const Footstep& footstep, const std::string& label) {
  return AfterEdit(editor_.Replace(footstep, label));
}
bool AnnotationSession::Undo() { return AfterEdit(editor_.Undo()); }
bool AnnotationSession::Redo() { return AfterEdit(editor_.Redo()); }

}  // namespace trailpatch
