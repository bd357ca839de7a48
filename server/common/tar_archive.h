// A POSIX ustar archive of small files, built in memory: the fleet's .plan files in one
// download that every system's tar (and QGroundControl users' file managers) opens.
#pragma once

#include <string>
#include <vector>

namespace lakewatch {

struct ArchiveFile {
  std::string name;  // at most 100 bytes, no folders
  std::string contents;
};

// 512-byte headers (name, mode 0644, size and mtime in octal, checksum), each file's bytes
// padded to 512, two zero blocks at the end (POSIX.1-1988 ustar).
std::string TarArchive(const std::vector<ArchiveFile>& files, long long mtime_seconds);

}  // namespace lakewatch
