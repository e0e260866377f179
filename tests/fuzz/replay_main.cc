// The gcc build's stand-in for libFuzzer's driver: feeds every file named on
// the command line (or found directly inside a named directory) to the fuzz
// target once, so the seed corpus and every regression input are replayed on
// each ctest run even where clang is not installed. A crash, sanitizer report
// or abort fails the test like any other; an argument that names nothing
// fails too, so a mistyped corpus path cannot make the test pass vacuously.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

bool ReadFile(const std::filesystem::path& path, std::vector<uint8_t>* bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  bytes->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE_OR_DIRECTORY...\n", argv[0]);
    return 2;
  }
  int replayed = 0;
  for (int a = 1; a < argc; ++a) {
    const fs::path arg(argv[a]);
    std::error_code error;
    std::vector<fs::path> files;
    if (fs::is_directory(arg, error)) {
      for (const fs::directory_entry& entry : fs::directory_iterator(arg, error))
        if (entry.is_regular_file()) files.push_back(entry.path());
      std::sort(files.begin(), files.end());
    } else if (fs::is_regular_file(arg, error)) {
      files.push_back(arg);
    }
    if (files.empty()) {
      std::fprintf(stderr, "%s: %s: no input files there\n", argv[0], argv[a]);
      return 2;
    }
    for (const fs::path& file : files) {
      std::vector<uint8_t> bytes;
      if (!ReadFile(file, &bytes)) {
        std::fprintf(stderr, "%s: %s: cannot read\n", argv[0], file.c_str());
        return 2;
      }
      // libFuzzer never passes a null pointer for an empty input either.
      static const uint8_t kEmpty = 0;
      LLVMFuzzerTestOneInput(bytes.empty() ? &kEmpty : bytes.data(), bytes.size());
      ++replayed;
    }
  }
  std::printf("replayed %d inputs without a crash\n", replayed);
  return 0;
}
