#include "core/common/capped_text.h"

namespace palletdock {

std::string CappedText(const std::string& text, size_t max_bytes) {
  size_t keep = text.size();
  if (keep > max_bytes) {
    keep = max_bytes;
    // Not inside a UTF-8 sequence: back up over continuation bytes.
    while (keep > 0 && (static_cast<unsigned char>(text[keep]) & 0xC0) == 0x80) --keep;
  }
  std::string safe;
  safe.reserve(keep + 32);
  for (size_t i = 0; i < keep; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    // Newline and tab stay: the log quotes them, gRPC carries them.
    safe += (c < 0x20 && c != '\n' && c != '\t') || c == 0x7F ? '?' : text[i];
  }
  if (keep < text.size()) safe += "...[" + std::to_string(text.size() - keep) + " bytes cut]";
  return safe;
}

}  // namespace palletdock
