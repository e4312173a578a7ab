#pragma once
/// \file output_folder.hpp
/// What keeps an output folder consistent: one writer at a time (FolderLock), the
/// campaign's identity written beside the records (Manifest, manifest.json), and files that are
/// either complete or absent (write_file_atomic, remove_outputs).
///
/// Why a lock: two processes on one --out (a requeued Slurm task beside a stale one) each
/// rewrite runs.jsonl from what they read, so one silently deletes the other's records. flock()
/// is released by the kernel when the holder dies, so a kill -9 never leaves a stale lock.
///
/// Why a manifest: records are a pure function of (scenario text, run, campaign seed, binary);
/// --resume and merge must refuse to mix records whose seed or scenario text differ, and a
/// folder must say how it was produced.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "swarmform/experiments/scenario.hpp"

namespace swarmform::experiments {

/// Name of the lock file inside an output folder.
inline constexpr const char* kLockFileName = ".swarmform.lock";
/// Name of the manifest inside an output folder.
inline constexpr const char* kManifestFileName = "manifest.json";

/// Exclusive, non-blocking flock() on the folder DIR itself (and on DIR/.swarmform.lock), held
/// while the object lives: deleting the lock file lets no second writer in. The file holds the
/// holder's pid, host and start time so a refused writer can name it; it is never followed
/// through a symbolic link. Where a folder cannot be flocked (NFS), the file's lock alone.
class FolderLock {
 public:
  /// How the folder is used.
  enum class Mode {
    Write,  ///< exclusive: the one writer (campaigns, merge --out)
    Read,   ///< shared: merge's inputs, so a shard still being written is not merged half-done;
            ///< a read-only folder without a lock file is read unlocked
  };
  /// Takes the lock (DIR must exist). Throws std::runtime_error naming the folder and the
  /// holder's pid and host when another process holds it (for Read: holds it for writing), or
  /// when the file cannot be created (Write).
  explicit FolderLock(const std::filesystem::path& dir, Mode mode = Mode::Write);
  /// Releases the lock (closes the descriptors; the file stays).
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;             ///< not copyable: one owner
  FolderLock& operator=(const FolderLock&) = delete;  ///< not copyable: one owner

 private:
  void release() noexcept;  ///< closes both descriptors
  int fd_ = -1;             ///< DIR/.swarmform.lock, or -1
  int dir_fd_ = -1;         ///< DIR itself (O_DIRECTORY): the lock that excludes
};

/// Creates DIR and its parents if missing; throws std::runtime_error naming it otherwise.
void ensure_folder(const std::filesystem::path& dir);

/// Writes `text` to PATH.tmp, flushes and renames it over `path`; on any failure removes the
/// temporary and throws std::runtime_error naming the file, so `path` is old or new, never half.
/// The temporary is created O_EXCL | O_NOFOLLOW relative to the folder (a symbolic link planted
/// as PATH.tmp is removed, its target untouched); a link at `path` is replaced, not followed.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

/// Removes every file a campaign or merge writes into DIR (runs.*, manifest.json, summary.md,
/// table-3-*.*, fig-*.svg, index.html, the trace files in DIR/traces, and their .tmp files); other
/// files are left alone. Used by --overwrite so old tables never sit beside new records.
void remove_outputs(const std::filesystem::path& dir);

/// True when DIR holds any record file (runs.jsonl or runs.csv, even empty).
bool holds_records(const std::filesystem::path& dir);

/// open(2) of PATH with `flags` | O_NOFOLLOW | O_CLOEXEC, relative to a descriptor of its folder
/// (mode 0644 when created): a symbolic link as the last component fails with ELOOP. Returns the
/// descriptor or -1 (errno set).
int open_in_folder(const std::filesystem::path& path, int flags);

/// One scenario of a campaign, as the manifest stores it.
struct ManifestScenario {
  std::string name;    ///< Scenario::name
  std::string source;  ///< file name or builtin:NAME
  std::string hash;    ///< scenario_hash(text, library_hash)
  std::string text;    ///< the TOML text verbatim
  /// kind = "plugin" only (empty otherwise, and then absent from manifest.json): the policy
  /// library's path, its content hash (policy_library.hpp) and its label "NAME@VERSION". The
  /// library hash is part of `hash`, so a different library is a different campaign.
  std::string library;
  std::string library_hash;  ///< "fnv1a64:..." of the library's bytes
  std::string policy;        ///< the plug-in's name@version (the records' `policy`)
};

/// A study's identity in manifest.json ("study"): which study made the folder and with which
/// runs, so `merge` and `report` rebuild its table from the records alone.
struct StudyIdentity {
  std::string name;    ///< study name ("" = the folder is not a study's)
  long runs = 0;       ///< --runs (0 = the study's default)
  bool quick = false;  ///< --quick
};

/// The identity of a campaign (manifest.json).
struct Manifest {
  std::string tool = "swarmform";           ///< always "swarmform"
  std::string version;                      ///< project version at build time
  std::string git_commit;                   ///< commit at configure time or "unknown"
  std::string build_type;                   ///< CMAKE_BUILD_TYPE
  std::vector<std::string> command_line;    ///< argv of the writing command
  std::uint64_t campaign_seed = 0;          ///< --seed
  std::vector<ManifestScenario> scenarios;  ///< every scenario, by name
  std::string shard = "1/1";                ///< "K/N", or "merged"
  std::string start_time;                   ///< ISO 8601 UTC
  std::string end_time;                     ///< ISO 8601 UTC; empty while running
  std::string cpu_model;                    ///< "model name" of /proc/cpuinfo
  std::string host;                         ///< host name
  StudyIdentity study;                      ///< "study" (a `swarmform study` folder) or none
};

/// scenario_hash(text) when `library_hash` is empty, else the hash of the text followed by a
/// line naming the policy library's hash (a plug-in scenario's identity).
std::string scenario_hash(const std::string& text, const std::string& library_hash);
/// "fnv1a64:" and 16 hex digits of the FNV-1a hash of `text`.
std::string scenario_hash(const std::string& text);
/// "swarmform 0.1.0 (commit 7393bd6..., Release build)": what `swarmform --version` prints,
/// from the same build identity as manifest.json.
std::string version_text();
/// The current time as ISO 8601 UTC ("2026-12-16T14:53:15Z").
std::string utc_now();
/// The CPU's model name: the "model name" line of /proc/cpuinfo (what `lscpu` prints on x86),
/// "unknown" where there is none (e.g. ARM). Recorded in manifests and benchmark contexts,
/// because absolute times are comparable only on one CPU model.
std::string cpu_model();
/// A manifest for this binary and machine, started now, with `scenarios` in order.
Manifest new_manifest(std::uint64_t campaign_seed, std::span<const Scenario> scenarios,
                      std::string shard, std::vector<std::string> command_line);
/// The ManifestScenario of a scenario (name, source, hash, text).
ManifestScenario manifest_scenario(const Scenario& scenario);
/// Adds `s` to m.scenarios, replacing one of the same name (order of first appearance kept).
void add_scenario(Manifest& m, const ManifestScenario& s);
/// manifest.json text (pretty-printed JSON, ends in a newline).
std::string to_json(const Manifest& m);
/// Reads DIR/manifest.json; nothing when absent; throws std::runtime_error naming the file
/// when it is not a manifest.
std::optional<Manifest> read_manifest(const std::filesystem::path& dir);
/// Writes DIR/manifest.json atomically.
void write_manifest(const std::filesystem::path& dir, const Manifest& m);

/// Throws std::runtime_error naming what differs when records made under `existing` (read from
/// `where`) may not be mixed with a campaign of `seed` and `scenarios`: another campaign seed,
/// or a scenario of the same name whose text differs. Scenarios only one side has are fine.
void check_compatible(const Manifest& existing, const std::string& where, std::uint64_t seed,
                      std::span<const ManifestScenario> scenarios, const std::string& ours);

}  // namespace swarmform::experiments
