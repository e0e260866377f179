#include "tests/fuzz/scratch_file.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace palletdock::fuzz {

ScratchFile::ScratchFile(const std::string& name) {
  std::error_code error;
  std::string pattern = (std::filesystem::temp_directory_path(error) / "palletdock-fuzz-XXXXXX");
  if (error || mkdtemp(pattern.data()) == nullptr) {
    std::perror("palletdock fuzz: cannot create a scratch directory");
    std::abort();
  }
  directory_ = pattern;
  path_ = directory_ + "/" + name;
}

ScratchFile::~ScratchFile() {
  std::error_code error;
  std::filesystem::remove_all(directory_, error);
}

const std::string& ScratchFile::Write(const uint8_t* data, size_t size) {
  std::ofstream out(path_, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::perror("palletdock fuzz: cannot write the scratch file");
    std::abort();
  }
  return path_;
}

}  // namespace palletdock::fuzz
