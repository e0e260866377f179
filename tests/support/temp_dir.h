#ifndef PALLETDOCK_TESTS_SUPPORT_TEMP_DIR_H_
#define PALLETDOCK_TESTS_SUPPORT_TEMP_DIR_H_

#include <stdlib.h>  // mkdtemp

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace palletdock {

// A new, empty directory under the system's temporary directory (TMPDIR, else
// /tmp): `prefix` plus six random characters (mkdtemp), so that two checkouts
// running the suite at once, or two ctest processes, never share a test's
// files. The caller removes it.
inline std::filesystem::path MakeUniqueTempDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("cannot create a temporary directory " + pattern);
  }
  return pattern;
}

// One such directory for the whole test process, removed with its content
// when the process exits: for tests that write a file or two without a
// fixture of their own.
inline const std::filesystem::path& ProcessTempDir() {
  struct Owned {
    std::filesystem::path path = MakeUniqueTempDir("palletdock_test");
    ~Owned() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Owned dir;
  return dir.path;
}

}  // namespace palletdock

#endif  // PALLETDOCK_TESTS_SUPPORT_TEMP_DIR_H_
