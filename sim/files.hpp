// Durable files: every output is written under a temporary name, flushed to the disk and
// renamed, so that a run killed at any moment (SIGKILL, power loss) leaves either the old or
// the new file under the final name, never half of one (CONTRACT.md "Run directory").
#pragma once
#include <string>

namespace vdwgran {

// Writes `text` to PATH.tmp, fsyncs it, renames it to PATH and fsyncs the directory.
void write_file_atomic(const std::string& path, const std::string& text);
// Copies SOURCE to DEST.tmp, fsyncs it, renames it to DEST and fsyncs the directory.
void copy_file_atomic(const std::string& source, const std::string& dest);
// Renames FROM to TO after fsyncing FROM, then fsyncs the directory of TO.
void rename_durably(const std::string& from, const std::string& to);
// Flushes a closed file's data to the disk (fsync through a fresh descriptor).
void fsync_path(const std::string& path);
// Appends one line to PATH with a single write (events.jsonl: lines never interleave).
void append_line(const std::string& path, const std::string& line);

}  // namespace vdwgran
