#include "core/model/srdf.h"

#include <tinyxml.h>

#include "absl/strings/str_cat.h"
#include "core/model/xml_nesting.h"

namespace taskseq::model {

absl::StatusOr<std::vector<std::pair<std::string, std::string>>> ParseSrdfDisabledPairs(
    absl::string_view srdf_xml) {
  if (absl::Status deep = CheckXmlNesting(srdf_xml, "srdf"); !deep.ok()) return deep;
  TiXmlDocument doc;
  doc.Parse(std::string(srdf_xml).c_str());
  if (doc.Error()) {
    return absl::InvalidArgumentError(
        absl::StrCat("srdf: line ", doc.ErrorRow(), ": ", doc.ErrorDesc()));
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return absl::InvalidArgumentError("srdf: no <robot> element");
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const TiXmlElement* e = robot->FirstChildElement("disable_collisions"); e != nullptr;
       e = e->NextSiblingElement("disable_collisions")) {
    const char* a = e->Attribute("link1");
    const char* b = e->Attribute("link2");
    if (a == nullptr || b == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("srdf: line ", e->Row(), ": disable_collisions needs link1 and link2"));
    }
    pairs.emplace_back(a, b);
  }
  return pairs;
}

}  // namespace taskseq::model
