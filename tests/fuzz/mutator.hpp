#pragma once
// A deterministic mutation fuzzer for the test suite: from a corpus of real inputs (case files,
// closure files, dumps, DEM files), each call of next() returns one input made by stacking one to
// four random edits on a corpus entry: bit flips, byte overwrites, deletions, duplicated spans,
// splices with another entry, truncation, tokens from a per-parser dictionary, and numbers swapped
// for extreme ones. Same seed, same sequence of inputs on every machine (the generator is
// std::mt19937_64, whose output the standard fixes, and no std:: distribution is used, since their
// algorithms are left to the library). The libFuzzer targets in bench/fuzz/ run the same parsers
// with coverage guidance; this one keeps a bounded, reproducible slice of that in every test run.
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace granseg::fuzz {

class Mutator {
 public:
  Mutator(std::vector<std::string> corpus, std::vector<std::string> dictionary, std::uint64_t seed)
      : corpus_(std::move(corpus)), dictionary_(std::move(dictionary)), random_(seed) {
    for (const char* token : {"0", "-1", "1e999", "-1e999", "1e-320", "nan", "inf", "-0", "4294967296",
                              "9223372036854775808", "18446744073709551616", "1e308", "0x10", "", " ", "\n"}) {
      dictionary_.emplace_back(token);
    }
  }

  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(random_() % n); }

  // The next input: a corpus entry with 1-4 edits (every 16th input is an entry unchanged but for
  // one truncation, so that every prefix length is visited often).
  std::string next() {
    std::string input = corpus_[below(corpus_.size())];
    if (random_() % 16 == 0) {
      input.resize(below(input.size() + 1));
      return input;
    }
    const std::size_t edits = 1 + below(4);
    for (std::size_t e = 0; e < edits; ++e) edit(input);
    return input;
  }

 private:
  std::vector<std::string> corpus_;
  std::vector<std::string> dictionary_;
  std::mt19937_64 random_;

  const std::string& token() { return dictionary_[below(dictionary_.size())]; }

  void edit(std::string& s) {
    const std::size_t at = below(s.size() + 1);
    switch (below(9)) {
      case 0:  // flip one bit
        if (!s.empty()) s[below(s.size())] ^= static_cast<char>(1u << below(8));
        break;
      case 1:  // overwrite one byte with any value
        if (!s.empty()) s[below(s.size())] = static_cast<char>(below(256));
        break;
      case 2:  // delete a span
        s.erase(at, 1 + below(64));
        break;
      case 3: {  // duplicate a span somewhere else
        if (s.empty()) break;
        const std::size_t from = below(s.size());
        const std::string piece = s.substr(from, 1 + below(64));
        s.insert(below(s.size() + 1), piece);
        break;
      }
      case 4: {  // splice: this entry's head, another entry's tail
        const std::string& other = corpus_[below(corpus_.size())];
        s = s.substr(0, at) + other.substr(below(other.size() + 1));
        break;
      }
      case 5:  // truncate
        s.resize(at);
        break;
      case 6:  // insert a dictionary token
        s.insert(at, token());
        break;
      case 7:  // replace a token with one from the dictionary
        s.replace(at, below(12), token());
        break;
      default:  // replace the number that starts at or after `at` with an extreme one
        replace_number(s, at);
        break;
    }
  }

  void replace_number(std::string& s, std::size_t at) {
    const auto is_number_char = [](char c) {
      return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E';
    };
    std::size_t first = at;
    while (first < s.size() && !(s[first] >= '0' && s[first] <= '9')) ++first;
    if (first == s.size()) return;
    std::size_t last = first;
    while (last < s.size() && is_number_char(s[last])) ++last;
    static const char* const extremes[] = {"0",
                                           "-1",
                                           "1e999",
                                           "1e-320",
                                           "-0",
                                           "4294967296",
                                           "9223372036854775807",
                                           "9223372036854775808",
                                           "-9223372036854775809",
                                           "1e308",
                                           "2.5",
                                           "1e6",
                                           "100000000",
                                           "3"};
    s.replace(first, last - first, extremes[below(std::size(extremes))]);
  }
};

}  // namespace granseg::fuzz
