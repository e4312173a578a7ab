// Output-folder lock, manifest and atomic files (see output_folder.hpp).
#include "swarmform/experiments/output_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "build_info.inc"  // generated at configure time: kToolVersion, kGitCommit, kBuildType
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/policy_library.hpp"

namespace swarmform::experiments {
namespace {

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string read_small_file(int fd) {
  std::string text;
  char buf[512];
  if (lseek(fd, 0, SEEK_SET) < 0) return text;
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0 && text.size() < 4096;)
    text.append(buf, static_cast<std::size_t>(n));
  while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
  return text;
}

/// First line where two texts differ, as "line L: 'a' here, 'b' there".
std::string first_difference(const std::string& ours, const std::string& theirs) {
  std::istringstream a(ours), b(theirs);
  std::string la, lb;
  for (long line = 1;; ++line) {
    const bool ha = static_cast<bool>(std::getline(a, la));
    const bool hb = static_cast<bool>(std::getline(b, lb));
    if (!ha && !hb) return "the texts differ only in line ends";
    if (!ha) la = "<end of text>";
    if (!hb) lb = "<end of text>";
    if (!ha || !hb || la != lb)
      return "first difference at line " + std::to_string(line) + ": '" + la + "' now, '" + lb +
             "' in the folder";
  }
}

/// When two texts differ in their [rules] profile: how --rules makes that difference (it writes
/// `profile = ...` into the text), so the refusal names the option that caused it.
std::string rules_hint(const std::string& ours, const std::string& theirs) {
  auto profile = [](const std::string& text) {
    const std::size_t at = text.find("profile");
    if (at == std::string::npos) return std::string("none (the file's default)");
    const std::size_t end = text.find('\n', at);
    return text.substr(at, end == std::string::npos ? std::string::npos : end - at);
  };
  const std::string a = profile(ours), b = profile(theirs);
  if (a == b) return "";
  return " (the rules profile differs: " + a + " now, " + b +
         " in the folder; --rules text|engine writes it into the scenario text: pass the --rules "
         "the folder was run with, or none if it was run without)";
}

}  // namespace

FolderLock::FolderLock(const std::filesystem::path& dir, Mode mode) {
  const std::filesystem::path path = dir / kLockFileName;
  const int kind = mode == Mode::Write ? LOCK_EX : LOCK_SH;
  // The lock is held on the folder itself (an O_DIRECTORY descriptor): deleting or replacing
  // .swarmform.lock cannot let a second writer in. The file only names the holder.
  dir_fd_ = open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd_ < 0)
    throw std::runtime_error("'" + dir.string() +
                             "': cannot open the folder: " + std::strerror(errno));
  auto refuse = [&](int err) {
    std::string holder;
    const int hold = openat(dir_fd_, kLockFileName, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (hold >= 0) {
      holder = read_small_file(hold);
      close(hold);
    }
    release();
    if (err != EWOULDBLOCK)
      throw std::runtime_error(path.string() + ": cannot lock: " + std::strerror(err));
    if (holder.empty()) holder = "pid unknown (it is starting, or its lock file was deleted)";
    throw std::runtime_error(std::string(mode == Mode::Write ? "output" : "input") + " folder '" +
                             dir.string() + "' is in use by another swarmform process (" + holder +
                             "); " +
                             (mode == Mode::Write ? "wait for it to finish or choose another --out"
                                                  : "wait for it to finish before merging"));
  };
  if (flock(dir_fd_, kind | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK) refuse(errno);
    // A file system that cannot flock a folder (NFS emulates flock with POSIX locks, and an
    // exclusive one needs a descriptor open for writing, which a folder cannot have): the lock
    // file alone, as before issue 36, rather than no campaign at all on such a file system.
    // The descriptor stays open: the lock file is opened relative to it.
  }
  // O_NOFOLLOW: a symbolic link planted as the lock file is refused, never written through.
  fd_ = openat(dir_fd_, kLockFileName, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0 && errno == ELOOP) {
    release();
    throw std::runtime_error(path.string() +
                             ": is a symbolic link: refused (swarmform writes no file through a "
                             "link; remove it)");
  }
  if (fd_ < 0 && mode == Mode::Read) {
    fd_ = openat(dir_fd_, kLockFileName, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);  // read-only folder
    if (fd_ < 0) return;  // no lock file and none can be made: the folder lock still holds
  }
  if (fd_ < 0) {
    const int err = errno;
    release();
    throw std::runtime_error(path.string() + ": cannot create the lock file: " +
                             std::strerror(err) + " (is the output folder writable?)");
  }
  // The file's own flock as well: a swarmform older than the folder lock still sees it held.
  if (flock(fd_, kind | LOCK_NB) != 0) refuse(errno);
  if (mode == Mode::Read) return;  // readers leave the writer's name in the file
  // We hold the lock: record who we are for the next writer's message. Best effort: the lock
  // itself is what excludes, the text only names the holder.
  const std::string me =
      "pid " + std::to_string(getpid()) + " on host " + host_name() + ", since " + utc_now();
  if (ftruncate(fd_, 0) == 0 && lseek(fd_, 0, SEEK_SET) == 0) {
    const ssize_t written = write(fd_, me.data(), me.size());
    (void)written;
  }
}

void FolderLock::release() noexcept {
  if (fd_ >= 0) close(fd_);  // closing releases the flocks
  if (dir_fd_ >= 0) close(dir_fd_);
  fd_ = dir_fd_ = -1;
}

FolderLock::~FolderLock() { release(); }

void ensure_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw std::runtime_error("cannot create the output folder '" + dir.string() +
                             "': " + (ec ? ec.message() : "not a directory"));
}

int open_in_folder(const std::filesystem::path& path, int flags) {
  const std::filesystem::path parent = path.has_parent_path() ? path.parent_path() : ".";
  const std::string name = path.filename().string();
  const int dir = open(parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) return -1;
  const int fd = openat(dir, name.c_str(), flags | O_NOFOLLOW | O_CLOEXEC, 0644);
  const int err = errno;
  close(dir);
  errno = err;
  return fd;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path parent = path.has_parent_path() ? path.parent_path() : ".";
  const std::string name = path.filename().string(), tmp_name = name + ".tmp";
  const std::filesystem::path tmp = path.string() + ".tmp";
  // Everything relative to one descriptor of the folder: a symbolic link planted as NAME.tmp is
  // removed (unlinkat removes the link, not its target) and the temporary is created O_EXCL |
  // O_NOFOLLOW, so no byte reaches a file outside the folder.
  const int dir = open(parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0)
    throw std::runtime_error(path.string() + ": cannot be written: the folder cannot be opened (" +
                             std::strerror(errno) + ")");
  int fd = -1;
  auto fail = [&](const std::string& why) {
    if (fd >= 0) close(fd);
    unlinkat(dir, tmp_name.c_str(), 0);  // never leave a half file behind
    close(dir);
    throw std::runtime_error(path.string() + ": " + why);
  };
  if (unlinkat(dir, tmp_name.c_str(), 0) != 0 && errno != ENOENT)
    fail("a stale " + tmp.filename().string() + " cannot be removed: " + std::strerror(errno));
  fd = openat(dir, tmp_name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0)
    fail(std::string("cannot be written (") + std::strerror(errno) +
         "; is the output folder writable?)");
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(std::string("write failed (") + std::strerror(errno) + "; disk full?)");
    done += static_cast<std::size_t>(n);
  }
  const int closed = close(fd);
  fd = -1;
  if (closed != 0) fail(std::string("write failed (") + std::strerror(errno) + "; disk full?)");
  if (renameat(dir, tmp_name.c_str(), dir, name.c_str()) != 0)
    fail(std::string("cannot be replaced: ") + std::strerror(errno));
  close(dir);
}

void remove_outputs(const std::filesystem::path& dir) {
  std::error_code ec;
  std::vector<std::filesystem::path> doomed;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    std::string name = e.path().filename().string();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0)
      name.resize(name.size() - 4);
    auto ends = [&](const char* suffix) {
      const std::size_t n = std::strlen(suffix);
      return name.size() >= n && name.compare(name.size() - n, n, suffix) == 0;
    };
    const bool ours = name == "runs.csv" || name == "runs.jsonl" || name == kManifestFileName ||
                      name == "summary.md" || name == "index.html" ||
                      name.rfind("table-3-", 0) == 0 || name == "sweep.md" || name == "sweep.csv" ||
                      name == "sweep.tex" || name == "formation-change.md" ||
                      name == "formation-change.csv" || name == "formation-change.tex" ||
                      name == "summary.csv" || name == "summary.tex" || name == "study.md" ||
                      name == "study.csv" || name == "study.tex" || name == "summary.json" ||
                      name == "sweep.json" || name == "study.json" ||
                      (name.rfind("fig-", 0) == 0 && ends(".svg"));
    if (ours) doomed.push_back(e.path());
  }
  if (ec) throw std::runtime_error("cannot list the output folder '" + dir.string() + "'");
  // DIR/traces (report's default trace folder): the trace files a campaign writes there
  // (NAME-runI-POLICY.csv[.gz][.tmp]); old traces beside new records would be played as theirs.
  const std::filesystem::path traces = dir / "traces";
  if (std::filesystem::is_directory(std::filesystem::symlink_status(traces, ec))) {
    for (const auto& e : std::filesystem::directory_iterator(traces, ec)) {
      if (!e.is_regular_file() && !e.is_symlink()) continue;
      const std::string name = e.path().filename().string();
      if (name.find("-run") != std::string::npos &&
          (name.ends_with(".csv") || name.ends_with(".csv.gz") || name.ends_with(".csv.tmp") ||
           name.ends_with(".csv.gz.tmp")))
        doomed.push_back(e.path());
    }
    if (ec) throw std::runtime_error("cannot list the trace folder '" + traces.string() + "'");
  }
  for (const auto& p : doomed) {
    std::filesystem::remove(p, ec);
    if (ec) throw std::runtime_error(p.string() + ": cannot be removed: " + ec.message());
  }
}

bool holds_records(const std::filesystem::path& dir) {
  // Any record file counts: a folder with runs.csv but no runs.jsonl (a copy, a crash between
  // the two renames) is not empty and must not be replaced without --overwrite.
  for (const char* name : {"runs.jsonl", "runs.csv"}) {
    std::error_code ec;
    const auto status = std::filesystem::symlink_status(dir / name, ec);
    if (!ec && std::filesystem::exists(status)) return true;
  }
  return false;
}

std::string scenario_hash(const std::string& text) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(fnv1a(text)));
  return buf;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) break;
    const std::size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? "unknown" : line.substr(start);
  }
  return "unknown";
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string scenario_hash(const std::string& text, const std::string& library_hash) {
  if (library_hash.empty()) return scenario_hash(text);
  return scenario_hash(text + "\n# policy library " + library_hash + "\n");
}

ManifestScenario manifest_scenario(const Scenario& sc) {
  if (sc.policy != PolicyKind::Plugin) return {sc.name, sc.source, scenario_hash(sc.text), sc.text, {}, {}, {}};
  const PolicyLibrary& lib = load_policy_library(sc.plugin.path);
  return {sc.name,   sc.source, scenario_hash(sc.text, lib.hash), sc.text,
          lib.path, lib.hash,  lib.label()};
}

void add_scenario(Manifest& m, const ManifestScenario& s) {
  for (ManifestScenario& old : m.scenarios)
    if (old.name == s.name) {
      old = s;
      return;
    }
  m.scenarios.push_back(s);
}

std::string version_text() {
  return std::string("swarmform ") + kToolVersion + " (commit " + kGitCommit + ", " +
         (std::string(kBuildType).empty() ? std::string("unknown") : std::string(kBuildType)) +
         " build)";
}

Manifest new_manifest(std::uint64_t campaign_seed, std::span<const Scenario> scenarios,
                      std::string shard, std::vector<std::string> command_line) {
  Manifest m;
  m.version = kToolVersion;
  m.git_commit = kGitCommit;
  m.build_type = kBuildType;
  m.command_line = std::move(command_line);
  m.campaign_seed = campaign_seed;
  for (const Scenario& sc : scenarios) add_scenario(m, manifest_scenario(sc));
  m.shard = std::move(shard);
  m.start_time = utc_now();
  m.cpu_model = cpu_model();
  m.host = host_name();
  return m;
}

std::string to_json(const Manifest& m) {
  nlohmann::ordered_json j;
  j["tool"] = m.tool;
  j["version"] = m.version;
  j["git_commit"] = m.git_commit;
  j["build_type"] = m.build_type;
  j["command_line"] = m.command_line;
  j["campaign_seed"] = m.campaign_seed;
  j["shard"] = m.shard;
  j["start_time"] = m.start_time;
  j["end_time"] =
      m.end_time.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(m.end_time);
  j["host"] = m.host;
  j["cpu_model"] = m.cpu_model;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const ManifestScenario& s : m.scenarios) {
    nlohmann::ordered_json e;
    e["name"] = s.name;
    e["source"] = s.source;
    e["hash"] = s.hash;
    e["text"] = s.text;
    if (!s.library_hash.empty()) {
      e["policy_library"] = s.library;
      e["policy_library_hash"] = s.library_hash;
      e["policy"] = s.policy;
    }
    list.push_back(std::move(e));
  }
  j["scenarios"] = std::move(list);
  if (!m.study.name.empty())  // only a study's folder has it: other manifests are unchanged
    j["study"] = {{"name", m.study.name}, {"runs", m.study.runs}, {"quick", m.study.quick}};
  return j.dump(2) + "\n";
}

std::optional<Manifest> read_manifest(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / kManifestFileName;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot be read");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    Manifest m;
    m.tool = j.at("tool").get<std::string>();
    m.version = j.at("version").get<std::string>();
    m.git_commit = j.at("git_commit").get<std::string>();
    m.build_type = j.at("build_type").get<std::string>();
    m.command_line = j.at("command_line").get<std::vector<std::string>>();
    if (!j.at("campaign_seed").is_number_unsigned())
      throw std::runtime_error("campaign_seed is not an unsigned integer");
    m.campaign_seed = j.at("campaign_seed").get<std::uint64_t>();
    m.shard = j.at("shard").get<std::string>();
    m.start_time = j.at("start_time").get<std::string>();
    m.end_time = j.at("end_time").is_null() ? "" : j.at("end_time").get<std::string>();
    m.host = j.value("host", "");
    m.cpu_model = j.value("cpu_model", "");
    for (const auto& e : j.at("scenarios")) {
      ManifestScenario s{e.at("name").get<std::string>(), e.at("source").get<std::string>(),
                         e.at("hash").get<std::string>(), e.at("text").get<std::string>(),
                         e.value("policy_library", ""), e.value("policy_library_hash", ""),
                         e.value("policy", "")};
      if (s.hash != scenario_hash(s.text, s.library_hash))
        throw std::runtime_error("scenario '" + s.name + "': hash does not match its text");
      m.scenarios.push_back(std::move(s));
    }
    if (const auto it = j.find("study"); it != j.end() && !it->is_null()) {
      m.study.name = it->at("name").get<std::string>();
      if (!it->at("runs").is_number_integer() || it->at("runs").get<long long>() < 0 ||
          it->at("runs").get<long long>() > 100000)
        throw std::runtime_error("study.runs must be an integer in [0, 100000]");
      m.study.runs = it->at("runs").get<long>();
      m.study.quick = it->at("quick").get<bool>();
    }
    return m;
  } catch (const std::exception& e) {  // nlohmann's parse/type errors and ours
    throw std::runtime_error(path.string() + ": not a swarmform manifest: " + e.what());
  }
}

void write_manifest(const std::filesystem::path& dir, const Manifest& m) {
  write_file_atomic(dir / kManifestFileName, to_json(m));
}

void check_compatible(const Manifest& existing, const std::string& where, std::uint64_t seed,
                      std::span<const ManifestScenario> scenarios, const std::string& ours) {
  if (existing.campaign_seed != seed)
    throw std::runtime_error(where + " was written with campaign seed " +
                             std::to_string(existing.campaign_seed) + ", " + ours + " has seed " +
                             std::to_string(seed) +
                             ": records of different seeds cannot be mixed (pass --seed " +
                             std::to_string(existing.campaign_seed) + " or use another folder)");
  for (const ManifestScenario& s : scenarios)
    for (const ManifestScenario& old : existing.scenarios)
      if (old.name == s.name && old.hash != s.hash && old.text == s.text &&
          old.library_hash != s.library_hash)
        throw std::runtime_error(
            where + ": scenario '" + s.name + "' was run with another policy library (" +
            (old.library.empty() ? "none" : old.library + ", " + old.library_hash) + ") than " +
            ours + " (" + (s.library.empty() ? "none" : s.library + ", " + s.library_hash) +
            "); records of different policy libraries cannot be mixed");
      else if (old.name == s.name && old.hash != s.hash)
        throw std::runtime_error(
            where + ": scenario '" + s.name + "' was run from a different text (" + old.source +
            ", " + old.hash + ") than " + ours + " (" + s.source + ", " + s.hash + "); " +
            first_difference(s.text, old.text) +
            "; records of different scenario texts cannot be mixed" + rules_hint(s.text, old.text));
}

}  // namespace swarmform::experiments
