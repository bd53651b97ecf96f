#include "core/model/collada_check.h"

#include <tinyxml.h>

#include <cstdint>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/common/status_macros.h"
#include "core/model/xml_nesting.h"

namespace taskseq::model {
namespace {

enum class ListKind { kNone, kIntegers, kReals, kWords };

ListKind KindOf(absl::string_view element) {
  if (element == "float_array") return ListKind::kReals;
  if (element == "p" || element == "vcount" || element == "v" || element == "h" ||
      element == "int_array") {
    return ListKind::kIntegers;
  }
  if (element == "Name_array" || element == "IDREF_array" || element == "bool_array") {
    return ListKind::kWords;
  }
  return ListKind::kNone;
}

/// What the lists of a file hold: numbers in all, and the entries of each array by its id.
struct Lists {
  int64_t numbers = 0;
  absl::flat_hash_map<std::string, int64_t> array_entries;
};

/// Counts the entries of `element`'s list, if it is one, into `lists` (and into `entries`);
/// the first non-number in a numeric list is an error naming its element.
absl::Status CountEntries(const TiXmlElement& element, absl::string_view what, Lists& lists,
                          int64_t& entries) {
  entries = 0;
  const ListKind kind = KindOf(element.ValueStr());
  if (kind == ListKind::kNone || element.GetText() == nullptr) return absl::OkStatus();
  for (absl::string_view token :
       absl::StrSplit(element.GetText(), absl::ByAnyChar(" \t\r\n"), absl::SkipEmpty())) {
    int64_t integer = 0;
    double real = 0;
    const bool number = kind == ListKind::kWords      ? true
                        : kind == ListKind::kIntegers ? absl::SimpleAtoi(token, &integer)
                                                      : absl::SimpleAtod(token, &real);
    if (!number) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": <", element.ValueStr(), "> holds '",
                                                     token.substr(0, 32), "', not a number"));
    }
    ++entries;
  }
  if (kind != ListKind::kWords) lists.numbers += entries;
  return absl::OkStatus();
}

/// CountEntries over `element` and its descendants. An array's `count` must be its entries.
absl::Status CollectLists(const TiXmlElement& element, absl::string_view what, Lists& lists) {
  int64_t entries = 0;
  if (absl::Status status = CountEntries(element, what, lists, entries); !status.ok()) {
    return status;
  }
  if (absl::EndsWith(element.ValueStr(), "_array")) {
    const char* count = element.Attribute("count");
    int64_t n = 0;
    // The count is required (an array without one was read as empty, then through a null
    // pointer), and must be what the array holds.
    if (count == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, ": <", element.ValueStr(), "> has no count"));
    }
    if (!absl::SimpleAtoi(count, &n) || n != entries) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": <", element.ValueStr(), " count='",
                                                     absl::string_view(count).substr(0, 32),
                                                     "'> holds ", entries, " entries"));
    }
    if (const char* id = element.Attribute("id"); id != nullptr) {
      lists.array_entries[id] = entries;
    }
  }
  for (const TiXmlElement* child = element.FirstChildElement(); child != nullptr;
       child = child->NextSiblingElement()) {
    if (absl::Status status = CollectLists(*child, what, lists); !status.ok()) return status;
  }
  return absl::OkStatus();
}

/// The integer attribute `name` of `element` (`fallback` when absent), or an error unless it
/// is in 0..most.
absl::StatusOr<int64_t> Count(const TiXmlElement& element, const char* name, int64_t fallback,
                              int64_t most, absl::string_view what) {
  const char* value = element.Attribute(name);
  if (value == nullptr) return fallback;
  int64_t n = 0;
  if (!absl::SimpleAtoi(value, &n) || n < 0 || n > most) {
    return absl::InvalidArgumentError(absl::StrCat(
        what, ": <", element.ValueStr(), " ", name, "='", absl::string_view(value).substr(0, 32),
        "'> is not a count of at most the ", most, " numbers the file holds"));
  }
  return n;
}

/// Checks every `count`, `stride` and `offset` of `element` and its descendants: none over
/// the file's numbers, and an accessor inside the array it reads.
absl::Status CheckCounts(const TiXmlElement& element, absl::string_view what, const Lists& lists) {
  const int64_t most = lists.numbers;
  TASKSEQ_ASSIGN_OR_RETURN(const int64_t count, Count(element, "count", 0, most, what));
  TASKSEQ_ASSIGN_OR_RETURN(const int64_t stride, Count(element, "stride", 1, most, what));
  if (element.ValueStr() == "accessor") {
    TASKSEQ_ASSIGN_OR_RETURN(const int64_t offset, Count(element, "offset", 0, most, what));
    const char* source = element.Attribute("source");
    const absl::string_view id = source == nullptr ? "" : absl::StripPrefix(source, "#");
    const auto array = lists.array_entries.find(id);
    if (array == lists.array_entries.end()) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": <accessor source='", id.substr(0, 32),
                                                     "'> names no array in the file"));
    }
    // assimp reads up to `stride` values for each of `count` elements from `offset` on.
    if (count > 0 && (stride == 0 || offset + count * stride > array->second)) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": <accessor source='", id.substr(0, 32),
                                                     "'> reads past its ", array->second,
                                                     " entries"));
    }
  }
  for (const TiXmlElement* child = element.FirstChildElement(); child != nullptr;
       child = child->NextSiblingElement()) {
    if (absl::Status status = CheckCounts(*child, what, lists); !status.ok()) return status;
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckColladaNumbers(absl::string_view dae, absl::string_view what) {
  if (absl::Status nesting = CheckXmlNesting(dae, what); !nesting.ok()) return nesting;
  TiXmlDocument document;
  document.Parse(std::string(dae).c_str());
  if (document.Error() || document.RootElement() == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": malformed XML: ", document.ErrorDesc()));
  }
  Lists lists;
  if (absl::Status status = CollectLists(*document.RootElement(), what, lists); !status.ok()) {
    return status;
  }
  return CheckCounts(*document.RootElement(), what, lists);
}

}  // namespace taskseq::model
