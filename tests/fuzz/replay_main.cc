// The short run of a fuzz target in `make test`, where libFuzzer is not linked (GCC):
// every input of the given files and folders (the committed corpus and the regression
// inputs of past findings), then --mutations inputs mutated from them with a fixed seed, so
// that a run is the same every time. A crash or failed property ends the run with the input
// written to fuzz-failure-TARGET.bin in the working folder.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz/fuzz_target.h"

extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace {

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Byte strings that parsers treat specially: brackets, quotes, escapes, numbers at the
// edges of their types, control bytes.
const std::vector<std::string> kInteresting = {"{",
                                               "}",
                                               "[",
                                               "]",
                                               "\"",
                                               ",",
                                               ":",
                                               "\\u0000",
                                               "\\",
                                               "\n",
                                               "\r\n",
                                               "\0",
                                               "\xff",
                                               "-1",
                                               "0",
                                               "1e308",
                                               "-1e308",
                                               "NaN",
                                               "Infinity",
                                               "4294967299",
                                               "18446744073709551616",
                                               "9223372036854775808",
                                               "1e-400",
                                               "null",
                                               "true",
                                               "[[[[[[[[",
                                               "]]]]]]]]",
                                               "%00",
                                               "../",
                                               "\r\n\r\n",
                                               "Content-Length: 99999999999\r\n",
                                               "Transfer-Encoding: chunked\r\n"};

std::string Mutate(std::string s, const std::vector<std::string>& corpus, std::mt19937_64& rng) {
  auto pick = [&](size_t n) { return n == 0 ? size_t{0} : static_cast<size_t>(rng() % n); };
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    const size_t at = pick(s.size() + 1);
    switch (rng() % 6) {
      case 0:  // flip a bit
        if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1 << (rng() % 8));
        break;
      case 1:  // a random byte
        s.insert(at, 1, static_cast<char>(rng() % 256));
        break;
      case 2: {  // delete a range
        const size_t n = std::min(s.size() - std::min(at, s.size()), pick(16) + 1);
        if (at < s.size()) s.erase(at, n);
        break;
      }
      case 3:  // an interesting string
        s.insert(at, kInteresting[pick(kInteresting.size())]);
        break;
      case 4: {  // repeat a range
        if (s.empty()) break;
        const size_t from = pick(s.size()), n = std::min(s.size() - from, pick(64) + 1);
        const std::string part = s.substr(from, n);
        for (size_t k = 0, times = 1 + pick(8); k < times; ++k) s.insert(at, part);
        break;
      }
      default: {  // splice in part of another input
        const std::string& other = corpus[pick(corpus.size())];
        if (other.empty()) break;
        const size_t from = pick(other.size());
        s.insert(std::min(at, s.size()), other.substr(from, pick(other.size() - from) + 1));
      }
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  long mutations = 0;
  std::vector<std::string> corpus;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "--help") {
      std::cout << "usage: " << argv[0] << " [--mutations N] FILE_OR_FOLDER...\n"
                << "Runs the fuzz target on every input, then on N inputs mutated from them.\n";
      return 0;
    }
    if (arg == "--mutations" && k + 1 < argc) {
      mutations = std::atol(argv[++k]);
      continue;
    }
    std::vector<std::filesystem::path> files;
    if (std::filesystem::is_directory(arg)) {
      for (const auto& entry : std::filesystem::directory_iterator(arg))
        if (entry.is_regular_file()) files.push_back(entry.path());
    } else if (std::filesystem::is_regular_file(arg)) {
      files.emplace_back(arg);
    } else {
      std::cerr << argv[0] << ": " << arg << ": no such file or folder\n";
      return 2;
    }
    std::sort(files.begin(), files.end());  // the same order, hence the same run, every time
    for (const auto& f : files) corpus.push_back(ReadFile(f));
  }
  if (corpus.empty()) {
    std::cerr << argv[0] << ": no inputs (give the corpus folder)\n";
    return 2;
  }
  const std::string name = std::filesystem::path(argv[0]).filename().string();
  auto run = [&](const std::string& input) {
    {  // written first, so that the input of a crash is there to reproduce it
      std::ofstream out("fuzz-failure-" + name + ".bin", std::ios::binary | std::ios::trunc);
      out << input;
    }
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(input.data()), input.size());
  };
  for (const std::string& input : corpus) run(input);
  std::mt19937_64 rng(20261217);
  for (long m = 0; m < mutations; ++m)
    run(Mutate(corpus[static_cast<size_t>(rng() % corpus.size())], corpus, rng));
  std::filesystem::remove("fuzz-failure-" + name + ".bin");
  std::cout << name << ": " << corpus.size() << " corpus inputs and " << mutations
            << " mutated inputs, no crash\n";
  return 0;
}
