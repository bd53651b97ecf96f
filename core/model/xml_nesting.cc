#include "core/model/xml_nesting.h"

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace taskseq::model {

namespace {

// The position just past the first `end` at or after `from`; npos when there is none.
size_t PastNext(absl::string_view xml, size_t from, absl::string_view end) {
  const size_t at = xml.find(end, from);
  return at == absl::string_view::npos ? at : at + end.size();
}

// The position just past the '>' that closes the tag starting at `from`, skipping quoted
// attribute values; npos when it never closes.
size_t PastTag(absl::string_view xml, size_t from) {
  char quote = '\0';
  for (size_t i = from; i < xml.size(); ++i) {
    const char c = xml[i];
    if (quote != '\0') {
      if (c == quote) quote = '\0';
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '>') {
      return i + 1;
    }
  }
  return absl::string_view::npos;
}

}  // namespace

absl::Status CheckXmlNesting(absl::string_view xml, absl::string_view what, int max_depth) {
  int depth = 0;
  size_t i = xml.find('<');
  while (i != absl::string_view::npos && i + 1 < xml.size()) {
    const absl::string_view rest = xml.substr(i);
    size_t next = absl::string_view::npos;
    if (absl::StartsWith(rest, "<!--")) {
      next = PastNext(xml, i + 4, "-->");
    } else if (absl::StartsWith(rest, "<![CDATA[")) {
      next = PastNext(xml, i + 9, "]]>");
    } else if (absl::StartsWith(rest, "<?")) {
      next = PastNext(xml, i + 2, "?>");
    } else if (absl::StartsWith(rest, "<!")) {
      next = PastTag(xml, i + 2);
    } else if (absl::StartsWith(rest, "</")) {
      next = PastTag(xml, i + 2);
      --depth;
    } else {
      next = PastTag(xml, i + 1);
      const bool empty_element = next != absl::string_view::npos && xml[next - 2] == '/';
      if (!empty_element && ++depth > max_depth) {
        return absl::InvalidArgumentError(
            absl::StrCat(what, ": elements nest more than ", max_depth, " deep (at byte ", i, ")"));
      }
    }
    if (next == absl::string_view::npos) break;
    i = xml.find('<', next);
  }
  return absl::OkStatus();
}

}  // namespace taskseq::model
