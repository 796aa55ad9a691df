#pragma once

// Writes JSON with every number at full precision (%.17g, so that it reads back to the same
// double), keys in the order given, and two-space indentation.

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace sceto_examples {

class JsonWriter {
 public:
  JsonWriter& begin_object() { return open('{'); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array() { return open('['); }
  JsonWriter& end_array() { return close(']'); }

  JsonWriter& key(const std::string& name) {
    separate();
    out_ += quoted(name) + ": ";
    after_key_ = true;
    return *this;
  }

  // Non-finite numbers have no JSON form and are written as null.
  JsonWriter& value(double number) {
    if (!std::isfinite(number)) return null();
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", number);
    return scalar(text);
  }
  JsonWriter& value(int number) { return scalar(std::to_string(number)); }
  JsonWriter& value(bool flag) { return scalar(flag ? "true" : "false"); }
  JsonWriter& value(const std::string& text) { return scalar(quoted(text)); }
  JsonWriter& value(const char* text) { return value(std::string(text)); }
  JsonWriter& null() { return scalar("null"); }

  const std::string& str() const { return out_; }

 private:
  JsonWriter& open(char bracket) {
    separate();
    out_ += bracket;
    first_.push_back(true);
    return *this;
  }

  JsonWriter& close(char bracket) {
    const bool empty = first_.back();
    first_.pop_back();
    if (!empty) newline();
    out_ += bracket;
    if (first_.empty()) out_ += '\n';
    return *this;
  }

  JsonWriter& scalar(const std::string& text) {
    separate();
    out_ += text;
    return *this;
  }

  // Before a key or a value: a comma after an earlier element, and the element's own line,
  // except for the value that follows its key.
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (first_.empty()) return;
    if (!first_.back()) out_ += ',';
    first_.back() = false;
    newline();
  }

  void newline() { out_ += '\n' + std::string(2 * first_.size(), ' '); }

  static std::string quoted(const std::string& text) {
    std::string result = "\"";
    for (unsigned char c : text) {
      if (c == '"' || c == '\\') {
        result += '\\';
        result += static_cast<char>(c);
      } else if (c < 0x20) {
        char escape[8];
        std::snprintf(escape, sizeof escape, "\\u%04x", c);
        result += escape;
      } else {
        result += static_cast<char>(c);
      }
    }
    return result + "\"";
  }

  std::string out_;
  std::vector<bool> first_;  // per open bracket: no element written yet
  bool after_key_ = false;
};

}  // namespace sceto_examples
