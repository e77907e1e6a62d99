#include "trailpatch/study/slurm.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

extern char** environ;

namespace trailpatch {
namespace {

const char kWhat[] = "trailpatch experiment --slurm";

bool HasSpaceOrNewline(const std::string& s) {
  return s.find_first_of(" \t\n\r") != std::string::npos;
}
bool HasNewline(const std::string& s) { return s.find_first_of("\n\r") != std::string::npos; }

// The trailpatch command line of one stage; `shard` is the shell word after --shard (sweep:
// after --point).
std::string StageCommand(const SlurmOptions& o, const std::string& stage, const std::string& shard) {
  std::string c;
  if (o.sweep_grid.empty()) {
    c = "exec " + ShellQuote(o.binary) + " experiment " + ShellQuote(o.config) + " --out " +
        ShellQuote(o.out) + " --stage " + stage;
    if (!shard.empty()) c += " --shard " + shard;
  } else {
    c = "exec " + ShellQuote(o.binary) + " sweep " + ShellQuote(o.config) + " --grid " +
        ShellQuote(o.sweep_grid) + " --out " + ShellQuote(o.out) +
        (shard.empty() ? std::string(" --summary") : " --point " + shard);
  }
  if (o.cpus_per_task > 0) c += " --threads " + std::to_string(o.cpus_per_task);
  else if (o.threads >= 0) c += " --threads " + std::to_string(o.threads);
  if (!o.profile.empty()) c += " --profile " + ShellQuote(o.profile);
  return c;
}

SlurmScript Script(const SlurmOptions& o, const std::string& stage, bool array) {
  SlurmScript s;
  s.stage = stage;
  s.path = o.out + "/slurm/" + stage + ".sbatch";
  s.array = array;
  std::string& t = s.text;
  t = "#!/bin/bash\n";
  if (o.sweep_grid.empty()) {
    t += "# trailpatch experiment, stage " + stage + (array ? " (job array: task K runs shard K/" +
         std::to_string(o.shards) + ")" : " (one step)") + ".\n";
    t += "# Written by `trailpatch experiment --slurm`; submit in order human, thresholds, auto, report,\n";
  } else {
    t += "# trailpatch sweep, " + stage + (array ? " (job array: task K runs grid point K)" : " (one step)") + ".\n";
    t += "# Written by `trailpatch sweep --slurm`; submit points, then summary\n";
  }
  t += "# each --dependency=afterok on the one before (DIR/slurm/submit.sh does).\n";
  t += "#SBATCH --job-name=trailpatch-" + stage + "\n";
  t += "#SBATCH --output=" + o.out + "/slurm/" + stage + (array ? "-%A_%a.log" : "-%j.log") + "\n";
  if (array) {
    t += "#SBATCH --array=0-" + std::to_string(o.shards - 1);
    if (o.array_throttle > 0) t += "%" + std::to_string(o.array_throttle);
    t += "\n";
  }
  if (!o.partition.empty()) t += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) t += "#SBATCH --time=" + o.time + "\n";
  if (o.cpus_per_task > 0) t += "#SBATCH --cpus-per-task=" + std::to_string(o.cpus_per_task) + "\n";
  for (const std::string& a : o.sbatch_args) t += "#SBATCH " + a + "\n";
  t += "set -eu\n";
  const std::string task = o.sweep_grid.empty()
                               ? "\"$SLURM_ARRAY_TASK_ID/" + std::to_string(o.shards) + "\""
                               : std::string("\"$SLURM_ARRAY_TASK_ID\"");
  t += StageCommand(o, stage, array ? task : "") + "\n";
  return s;
}

// One line when N exceeds the pieces of a sharded stage (or of both); empty when it does not.
std::string Note(size_t human, size_t automatic, int shards) {
  const auto n = static_cast<size_t>(shards);
  const bool h = human > 0 && n > human, a = automatic > 0 && n > automatic;
  const std::string head = "slurm: --shards " + std::to_string(shards) + " is more than the ";
  if (h && a)
    return head + std::to_string(human) + " human and " + std::to_string(automatic) +
           " auto pieces: their arrays' extra tasks will have nothing to do";
  if (!h && !a) return "";
  const size_t pieces = h ? human : automatic;
  return head + std::to_string(pieces) + (h ? " human" : " auto") + " piece" + (pieces == 1 ? "" : "s") +
         ": " + std::to_string(n - pieces) + " of its tasks will have nothing to do";
}

}  // namespace

void SlurmOptions::Check() const {
  auto fail = [](const std::string& what) { throw Error(std::string(kWhat) + ": " + what); };
  if (shards < 1) fail("--shards must be at least 1, got " + std::to_string(shards));
  if (array_throttle < 0) fail("--array-throttle must be at least 1, got " + std::to_string(array_throttle));
  if (cpus_per_task < 0) fail("--cpus-per-task must be at least 1, got " + std::to_string(cpus_per_task));
  for (const auto& [name, path] : {std::pair<const char*, const std::string&>{"the binary", binary},
                                   {"CONFIG", config}, {"--out", out}}) {
    if (path.empty() || path[0] != '/') fail(std::string(name) + " must be an absolute path, got '" + path + "'");
    if (HasNewline(path)) fail(std::string(name) + " holds a newline");
  }
  if (HasSpaceOrNewline(out)) fail("--out '" + out + "' holds whitespace, which an #SBATCH --output line cannot");
  if (HasSpaceOrNewline(partition)) fail("--partition '" + partition + "' holds whitespace");
  if (HasSpaceOrNewline(time)) fail("--time '" + time + "' holds whitespace");
  for (const std::string& a : sbatch_args) {
    if (Trim(a).empty()) fail("--sbatch-arg is empty");
    if (HasNewline(a)) fail("--sbatch-arg '" + a.substr(0, a.find_first_of("\n\r")) + "...' holds a newline");
    if (a[0] != '-') fail("--sbatch-arg '" + a + "' is not an option (expected e.g. --mem=4G)");
  }
}

SlurmPlan MakeSlurmPlan(const SlurmOptions& o) {
  o.Check();
  SlurmPlan plan;
  if (o.sweep_grid.empty())
    plan.scripts = {Script(o, "human", true), Script(o, "thresholds", false), Script(o, "auto", true),
                    Script(o, "report", false)};
  else
    plan.scripts = {Script(o, "points", true), Script(o, "summary", false)};
  std::string previous;
  for (const SlurmScript& s : plan.scripts) {
    std::string c = s.stage + "=$(sbatch --parsable";
    if (!previous.empty()) c += " --dependency=afterok:$" + previous;
    c += " " + ShellQuote(s.path) + ")";
    plan.commands.push_back(c);
    previous = s.stage;
  }
  const std::string last = plan.scripts.back().stage;
  plan.commands.push_back("echo \"" + last + " job: $" + last + "\"");
  const std::string note = Note(o.human_pieces, o.auto_pieces, o.shards);
  if (!note.empty()) plan.notes.push_back(note);
  return plan;
}

void WriteSlurmScripts(const SlurmPlan& plan) {
  for (const SlurmScript& s : plan.scripts) {
    MakeDirectories(s.path.substr(0, s.path.rfind('/')));
    WriteFileAtomic(s.path, s.text);
    ::chmod(s.path.c_str(), 0755);
  }
  if (plan.scripts.empty()) return;
  const std::string dir = plan.scripts[0].path.substr(0, plan.scripts[0].path.rfind('/'));
  std::string sh = "#!/bin/sh\n# Submits the experiment's stages, each afterok the one before.\nset -e\n";
  for (const std::string& c : plan.commands) sh += c + "\n";
  WriteFileAtomic(dir + "/submit.sh", sh);
  ::chmod((dir + "/submit.sh").c_str(), 0755);
}

std::vector<std::string> SbatchCommand(const SlurmPlan& plan, size_t i, const std::string& previous_id) {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  if (i > 0) argv.push_back("--dependency=afterok:" + previous_id);
  argv.push_back(plan.scripts.at(i).path);
  return argv;
}

std::vector<SlurmJob> SubmitSlurm(const SlurmPlan& plan,
                                  const std::function<std::string(const std::vector<std::string>&)>& run) {
  std::vector<SlurmJob> jobs;
  for (size_t i = 0; i < plan.scripts.size(); ++i) {
    const std::string reply = run(SbatchCommand(plan, i, jobs.empty() ? "" : jobs.back().id));
    std::string id(Trim(reply.substr(0, reply.find(';'))));
    const bool numeric = !id.empty() && id.find_first_not_of("0123456789") == std::string::npos;
    if (!numeric) {
      std::string done;
      for (const SlurmJob& j : jobs) done += (done.empty() ? "" : ", ") + j.stage + " " + j.id;
      throw Error(std::string(kWhat) + ": sbatch gave no job id for " + plan.scripts[i].stage + " (got '" +
                  std::string(Trim(reply)) + "')" + (done.empty() ? "" : "; already submitted: " + done));
    }
    jobs.push_back({plan.scripts[i].stage, id});
  }
  return jobs;
}

std::string FindSbatch() {
  const char* path = std::getenv("PATH");
  for (const std::string& dir : Split(path ? path : "", ':')) {
    const std::string p = (dir.empty() ? "." : dir) + "/sbatch";
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

std::string SbatchNotFoundMessage() {
  return "--submit: sbatch not found (install Debian's slurm-client, or run the stages by hand: "
         "README \"Running on a cluster\")";
}

std::string RunCommand(const std::vector<std::string>& argv) {
  char err_path[] = "/tmp/trailpatch-cmd-XXXXXX";
  const int err_fd = ::mkstemp(err_path);
  if (err_fd < 0) throw Error("cannot create a temporary file: " + std::string(std::strerror(errno)));
  ::unlink(err_path);
  int out[2];
  if (::pipe(out) != 0) throw Error("pipe: " + std::string(std::strerror(errno)));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawn_file_actions_adddup2(&fa, err_fd, 2);
  posix_spawn_file_actions_addclose(&fa, out[0]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(out[1]);
  if (rc != 0) {
    ::close(out[0]);
    ::close(err_fd);
    throw Error(argv[0] + ": cannot run: " + std::strerror(rc));
  }
  std::string stdout_text;
  char buf[4096];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    stdout_text.append(buf, static_cast<size_t>(n));
  }
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string err;
    ::lseek(err_fd, 0, SEEK_SET);
    for (ssize_t n; (n = ::read(err_fd, buf, sizeof buf)) > 0;) err.append(buf, static_cast<size_t>(n));
    ::close(err_fd);
    std::string last;
    for (const std::string& line : Split(err, '\n'))
      if (!Trim(line).empty()) last = std::string(Trim(line));
    std::string cmd;
    for (const std::string& a : argv) cmd += (cmd.empty() ? "" : " ") + ShellQuote(a);
    throw Error(cmd + ": " + (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                                 : std::string("killed by a signal")) +
                (last.empty() ? "" : ": " + last));
  }
  ::close(err_fd);
  return stdout_text;
}

std::string ShellQuote(const std::string& word) {
  const bool safe = !word.empty() &&
                    word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789_-+=./:,@%") == std::string::npos;
  if (safe) return word;
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace trailpatch
