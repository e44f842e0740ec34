// Runs the parsers' fuzz target without libFuzzer: every file of the seed
// corpus, then mutations of them (bit flips, bytes replaced, inserted and
// deleted, cuts, lines doubled and dropped, the reader byte changed). An
// input that escapes the readers as anything but an InputError terminates
// the program, failing the test. FUZZ_DUMP_FROM=N writes each mutation from
// the N-th on to /tmp/fuzz_input.bin before reading it (and names its reader
// on stderr), so the one that failed is left behind.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "parsers_fuzz.h"

namespace {

using Bytes = std::vector<uint8_t>;

Bytes Mutate(Bytes b, std::mt19937_64& rng) {
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && b.size() > 1; ++e) {
    const size_t at = 1 + rng() % (b.size() - 1);
    switch (rng() % 8) {
      case 0:
        b[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
        break;
      case 1:
        b[at] = static_cast<uint8_t>(rng());
        break;
      case 2:
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), static_cast<uint8_t>(rng()));
        break;
      case 3:
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at));
        break;
      case 4:
        b.resize(at);
        break;
      case 5: {  // a line doubled
        const size_t end = std::min(b.size(), at + 1 + rng() % 80);
        const Bytes line(b.begin() + static_cast<std::ptrdiff_t>(at),
                         b.begin() + static_cast<std::ptrdiff_t>(end));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(end), line.begin(), line.end());
        break;
      }
      case 6: {  // a span dropped
        const size_t end = std::min(b.size(), at + 1 + rng() % 40);
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
                b.begin() + static_cast<std::ptrdiff_t>(end));
        break;
      }
      case 7: {  // a characteristic token
        static const char* tokens[] = {"nan", "1e999", "-0",    "\xe9", "\"", ",",  "\n",
                                       ": ",  "- ",    "{",     "}",    "[",  "]",  "4e-320",
                                       "#",   "\t",    "---\n", "? ",   "&a", "*a", "\x00"};
        const std::string t = tokens[rng() % std::size(tokens)];
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), t.begin(), t.end());
        break;
      }
    }
  }
  if (rng() % 16 == 0 && !b.empty()) b[0] = static_cast<uint8_t>(rng());  // another reader
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: parsers_fuzz_replay CORPUS_DIR MUTATIONS\n");
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(argv[1]))
    files.push_back(entry.path());
  std::sort(files.begin(), files.end());  // the same mutations on every machine
  std::vector<Bytes> seeds;
  for (const auto& path : files) {
    std::ifstream in(path, std::ios::binary);
    seeds.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  for (const Bytes& s : seeds) LLVMFuzzerTestOneInput(s.data(), s.size());
  std::mt19937_64 rng(11);
  const long mutations = std::strtol(argv[2], nullptr, 10);
  for (long n = 0; n < mutations && !seeds.empty(); ++n) {
    const Bytes input = Mutate(seeds[rng() % seeds.size()], rng);
    if (std::getenv("FUZZ_DUMP_FROM") && n >= std::atol(std::getenv("FUZZ_DUMP_FROM"))) {
      std::ofstream("/tmp/fuzz_input.bin", std::ios::binary)
          .write(reinterpret_cast<const char*>(input.data()),
                 static_cast<std::streamsize>(input.size()));
      std::fprintf(stderr, "n=%ld reader=%d size=%zu\n", n,
                   input.empty() ? -1 : input[0] % stemcut::fuzz::kReaders, input.size());
    }
    LLVMFuzzerTestOneInput(input.data(), input.size());
  }
  std::printf(
      "parsers fuzz replay: %zu corpus files and %ld mutations, every input read or refused\n",
      seeds.size(), mutations);
  return 0;
}
