// Natural order of file names: digit runs compare as numbers ("2.obj" before "10.obj").
#pragma once

#include <algorithm>
#include <string>
#include <vector>

namespace coddyac::cooker {

// True when a sorts before b; runs of digits compare by value, then (equal values) by length,
// the rest byte by byte. A strict weak order, so names that differ only in leading zeros still
// have a fixed order.
inline bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      size_t i_end = i, j_end = j;
      while (i_end < a.size() && digit(a[i_end])) ++i_end;
      while (j_end < b.size() && digit(b[j_end])) ++j_end;
      size_t i_start = i, j_start = j;
      while (i_start + 1 < i_end && a[i_start] == '0') ++i_start;  // leading zeros
      while (j_start + 1 < j_end && b[j_start] == '0') ++j_start;
      size_t i_len = i_end - i_start, j_len = j_end - j_start;
      if (i_len != j_len) return i_len < j_len;
      int order = a.compare(i_start, i_len, b, j_start, j_len);
      if (order != 0) return order < 0;
      if (i_end - i != j_end - j) return i_end - i < j_end - j;
      i = i_end;
      j = j_end;
    } else {
      if (a[i] != b[j]) return (unsigned char)a[i] < (unsigned char)b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

inline void sort_naturally(std::vector<std::string>& names) { std::sort(names.begin(), names.end(), natural_less); }

}  // namespace coddyac::cooker
