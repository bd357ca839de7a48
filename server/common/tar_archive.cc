#include "common/tar_archive.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace lakewatch {

namespace {

// An octal number in a field of `width` bytes: width - 1 digits and a NUL.
void Octal(char* field, size_t width, unsigned long long value) {
  std::snprintf(field, width, "%0*llo", static_cast<int>(width - 1), value);
}

}  // namespace

std::string TarArchive(const std::vector<ArchiveFile>& files, long long mtime_seconds) {
  std::string out;
  for (const ArchiveFile& f : files) {
    char header[512];
    std::memset(header, 0, sizeof header);
    std::memcpy(header, f.name.data(), std::min<size_t>(f.name.size(), 100));
    Octal(header + 100, 8, 0644);  // mode
    Octal(header + 108, 8, 0);     // uid
    Octal(header + 116, 8, 0);     // gid
    Octal(header + 124, 12, f.contents.size());
    Octal(header + 136, 12, static_cast<unsigned long long>(mtime_seconds));
    header[156] = '0';  // a regular file
    std::memcpy(header + 257, "ustar", 6);
    std::memcpy(header + 263, "00", 2);
    // The checksum: the sum of the header's bytes with its own field read as spaces.
    std::memset(header + 148, ' ', 8);
    unsigned sum = 0;
    for (unsigned char c : header) sum += c;
    std::snprintf(header + 148, 8, "%06o", sum);
    header[155] = ' ';
    out.append(header, sizeof header);
    out += f.contents;
    out.append((512 - f.contents.size() % 512) % 512, '\0');
  }
  out.append(1024, '\0');
  return out;
}

}  // namespace lakewatch
