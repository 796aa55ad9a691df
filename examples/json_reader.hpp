#pragma once

// Strict reading of a JSON document: syntax errors by line and column, and every other
// complaint (unknown key, wrong type, value out of range) by the JSON path of the value, such
// as obstacles[3].half_extents[0], so that a user finds the mistake without guessing.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <sceto/sceto.hpp>

namespace sceto_examples {

// What is wrong with an input document, in words meant for its author.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

// "line L, column C" of the 1-based character position offset in text, as nlohmann counts the
// characters it has read.
inline std::string text_position(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i + 1 < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  const std::size_t column = offset > line_start ? offset - line_start : 1;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// Walks the text for nlohmann's parser and counts the characters it has read, so that what the
// parser reports without a position (a duplicate key, a number out of range) can be placed.
class CountingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  CountingIterator(const char* position, std::size_t* read) : position_(position), read_(read) {}
  reference operator*() const { return *position_; }
  CountingIterator& operator++() {
    ++position_;
    ++*read_;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const CountingIterator& other) const { return position_ == other.position_; }
  bool operator!=(const CountingIterator& other) const { return position_ != other.position_; }

 private:
  const char* position_;
  std::size_t* read_;
};

// The start (0-based) of the number literal that ends at or just before offset: the parser has
// read one character past a number when it reports it.
inline std::size_t number_start_before(const std::string& text, std::size_t offset) {
  const auto in_number = [](char c) {
    return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
  };
  std::size_t end = std::min(offset, text.size());
  while (end > 0 && !in_number(text[end - 1])) --end;
  std::size_t start = end;
  while (start > 0 && in_number(text[start - 1])) --start;
  return start;
}

// What parse_json checks beyond nlohmann, from the events of its SAX parser, without building a
// document: nlohmann's document parser with a callback looks through the enclosing array at the
// end of every object, which takes time in the square of the array's length (3.11).
class StrictJsonChecker {
 public:
  using json = nlohmann::json;

  StrictJsonChecker(const std::string& text, const std::size_t& read) : text_(text), read_(read) {}

  bool null() { return true; }
  bool boolean(bool) { return true; }
  bool number_integer(json::number_integer_t) { return true; }
  bool number_unsigned(json::number_unsigned_t) { return true; }
  bool number_float(json::number_float_t value, const json::string_t& literal) {
    // A literal below the smallest double reads as 0, which its author did not write.
    if (value == 0.0 && literal.find_first_of("123456789") < literal.find_first_of("eE")) {
      throw InputError(text_position(text_, number_start_before(text_, read_) + 1) + ": the number " + literal +
                       " is too small for a double (it would read as 0)");
    }
    return true;
  }
  bool string(json::string_t& value) { return no_nul(value, "string"); }
  bool binary(json::binary_t&) { return true; }
  bool start_object(std::size_t) {
    open_objects_.emplace_back();
    return true;
  }
  bool key(json::string_t& key) {
    no_nul(key, "key");
    const auto [earlier, first_time] = open_objects_.back().emplace(key, read_);
    if (!first_time) {
      throw InputError(text_position(text_, read_) + ": the key '" + key + "' is given twice in one object (first at " +
                       text_position(text_, earlier->second) + ")");
    }
    return true;
  }
  bool end_object() {
    open_objects_.pop_back();
    return true;
  }
  bool start_array(std::size_t) { return true; }
  bool end_array() { return true; }
  // A NUL (\u0000) in a string would cut short every message that quotes it.
  bool no_nul(const json::string_t& value, const char* what) const {
    if (value.find('\0') != json::string_t::npos) {
      throw InputError(text_position(text_, read_) + ": a " + what + " that holds a NUL character (\\u0000)");
    }
    return true;
  }
  // The document parse that follows reports it, with nlohmann's description.
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) { return false; }

 private:
  const std::string& text_;
  const std::size_t& read_;
  // The keys of each object being read, with the offset where each ended; a line and column
  // only for a message, as working one out reads the text from its start.
  std::vector<std::map<std::string, std::size_t>> open_objects_;
};

}  // namespace detail

// Parses text as JSON, strictly: a key given twice in one object is an error (nlohmann would
// keep the last silently), so is a number too large or too small for a double (nlohmann reads
// the small ones as 0), and so is a NUL character: in the text, where nlohmann would stop
// reading and ignore the rest, or escaped in a string (\u0000), which would cut short every
// message quoting it. Every error names its line and column.
inline nlohmann::json parse_json(const std::string& text) {
  const std::size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    throw InputError(detail::text_position(text, nul + 1) + ": a NUL character, which JSON text cannot hold");
  }
  std::size_t read = 0;
  detail::StrictJsonChecker checker(text, read);
  nlohmann::json::sax_parse(detail::CountingIterator(text.data(), &read),
                            detail::CountingIterator(text.data() + text.size(), &read), &checker);
  read = 0;
  const detail::CountingIterator first(text.data(), &read), last(text.data() + text.size(), &read);
  try {
    return nlohmann::json::parse(first, last);
  } catch (const nlohmann::json::parse_error& error) {
    // nlohmann's own text starts with its exception id and position; keep only the description.
    std::string description = error.what();
    const std::size_t cut = description.find("syntax error");
    description = cut == std::string::npos ? description : description.substr(cut);
    throw InputError(detail::text_position(text, error.byte) + ": JSON " + description);
  } catch (const nlohmann::json::out_of_range& error) {
    // A number too large for a double (406); the parser has read one character past it.
    std::string description = error.what();
    const std::size_t open = description.find('\''), close = description.rfind('\'');
    if (open == std::string::npos || close <= open) throw InputError(detail::text_position(text, read) + ": " + description);
    const std::string number = description.substr(open + 1, close - open - 1);
    const std::size_t start = text.rfind(number, read > 0 ? read - 1 : 0);
    throw InputError(detail::text_position(text, start == std::string::npos ? read : start + 1) + ": the number " +
                     number + " is too large for a double");
  }
}

// A value in a document together with its path, for checked access.
class JsonValue {
 public:
  JsonValue(const nlohmann::json& value, std::string path) : value_(&value), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  const nlohmann::json& raw() const { return *value_; }

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError((path_.empty() ? std::string("the document") : path_) + ": " + message);
  }

  // Requires an object whose keys are all in allowed.
  const JsonValue& expect_object(const std::vector<std::string>& allowed) const {
    if (!value_->is_object()) fail("must be an object, got " + type_name());
    for (const auto& item : value_->items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        std::string list;
        for (const auto& key : allowed) list += (list.empty() ? "" : ", ") + key;
        throw InputError("unknown key '" + child_path(item.key()) + "' (allowed here: " + list + ")");
      }
    }
    return *this;
  }

  bool has(const std::string& key) const { return value_->contains(key); }

  JsonValue at(const std::string& key) const {
    if (!value_->contains(key)) fail("the key '" + key + "' is required");
    return JsonValue((*value_)[key], child_path(key));
  }

  std::vector<JsonValue> elements() const {
    if (!value_->is_array()) fail("must be an array, got " + type_name());
    std::vector<JsonValue> result;
    for (std::size_t i = 0; i < value_->size(); ++i) {
      result.emplace_back((*value_)[i], path_ + "[" + std::to_string(i) + "]");
    }
    return result;
  }

  std::vector<JsonValue> elements(std::size_t count) const {
    std::vector<JsonValue> result = elements();
    if (result.size() != count) {
      fail("must have " + std::to_string(count) + " entries, got " + std::to_string(result.size()));
    }
    return result;
  }

  double number() const {
    if (!value_->is_number()) fail("must be a number, got " + type_name());
    return value_->get<double>();
  }

  long long integer() const {
    // nlohmann keeps an integer literal beyond 64 bits as a double: whole, but out of range.
    if (value_->is_number_float()) {
      const double x = value_->get<double>();
      if (std::isfinite(x) && std::floor(x) == x && std::abs(x) >= 0x1p63) {
        fail("is out of range, got " + sceto::detail::format_number(x));
      }
    }
    if (!value_->is_number_integer()) fail("must be an integer, got " + type_name());
    if (value_->is_number_unsigned() &&
        value_->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<long long>::max())) {
      fail("is out of range, got " + std::to_string(value_->get<std::uint64_t>()));
    }
    return value_->get<long long>();
  }

  // An integer in [least, most]: a value outside, written as an integer or not, is named with
  // the range.
  long long integer_in(long long least, long long most) const {
    const std::string range = "must lie in [" + std::to_string(least) + ", " + std::to_string(most) + "], got ";
    if (value_->is_number_float()) {
      const double x = value_->get<double>();
      if (std::isfinite(x) && std::floor(x) == x && (x < static_cast<double>(least) || x > static_cast<double>(most))) {
        fail(range + sceto::detail::format_number(x));
      }
    }
    if (value_->is_number_unsigned() && value_->get<std::uint64_t>() > static_cast<std::uint64_t>(std::max(most, 0LL))) {
      fail(range + std::to_string(value_->get<std::uint64_t>()));
    }
    const long long value = integer();
    if (value < least || value > most) fail(range + std::to_string(value));
    return value;
  }

  std::string string() const {
    if (!value_->is_string()) fail("must be a string, got " + type_name());
    return value_->get<std::string>();
  }

  std::string one_of(const std::vector<std::string>& choices) const {
    const std::string text = string();
    if (std::find(choices.begin(), choices.end(), text) == choices.end()) {
      std::string list;
      for (const auto& choice : choices) list += (list.empty() ? "'" : ", '") + choice + "'";
      fail("must be one of " + list + ", got '" + text + "'");
    }
    return text;
  }

 private:
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  std::string type_name() const {
    if (value_->is_number_integer()) return "an integer";
    if (value_->is_number()) return "a number";
    if (value_->is_string()) return "a string";
    if (value_->is_boolean()) return "a boolean";
    if (value_->is_null()) return "null";
    if (value_->is_array()) return "an array";
    return "an object";
  }

  const nlohmann::json* value_;
  std::string path_;
};

}  // namespace sceto_examples
