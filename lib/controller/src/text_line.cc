#include "stemcut/controller/text_line.h"

namespace stemcut::controller {

TextLine& TextLine::Text(const char* text) {
  while (*text != '\0' && size_ < kCapacity) buffer_[size_++] = *text++;
  buffer_[size_] = '\0';
  return *this;
}

TextLine& TextLine::U32(uint32_t value) {
  char digits[11];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  char text[11];
  for (int i = 0; i < n; ++i) text[i] = digits[n - 1 - i];
  text[n] = '\0';
  return Text(text);
}

TextLine& TextLine::Ms(uint32_t ms) {
  U32(ms / 1000).Text(".");
  const uint32_t frac = ms % 1000;
  const char text[4] = {static_cast<char>('0' + frac / 100),
                        static_cast<char>('0' + frac / 10 % 10), static_cast<char>('0' + frac % 10),
                        '\0'};
  return Text(text);
}

void TextLine::Clear() {
  size_ = 0;
  buffer_[0] = '\0';
}

}  // namespace stemcut::controller
