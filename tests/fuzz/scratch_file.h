#ifndef PALLETDOCK_TESTS_FUZZ_SCRATCH_FILE_H_
#define PALLETDOCK_TESTS_FUZZ_SCRATCH_FILE_H_

#include <cstddef>
#include <cstdint>
#include <string>

namespace palletdock::fuzz {

// The file readers (palletctl's request, calibration and model files,
// palletdockd's --config) take a path, not bytes, so the fuzz input is written
// to a file in a private directory created once per process and the real
// reader is called on it. Relative model paths inside a request then resolve
// in that directory, where nothing else lives.
class ScratchFile {
 public:
  // Creates the directory (aborts when it cannot: the target would test nothing).
  explicit ScratchFile(const std::string& name);
  ~ScratchFile();

  // Replaces the file's content with `size` bytes; returns its path.
  const std::string& Write(const uint8_t* data, size_t size);

  const std::string& path() const { return path_; }

 private:
  std::string directory_;
  std::string path_;
};

}  // namespace palletdock::fuzz

#endif  // PALLETDOCK_TESTS_FUZZ_SCRATCH_FILE_H_
