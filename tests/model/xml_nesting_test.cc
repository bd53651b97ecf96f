#include "core/model/xml_nesting.h"

#include <string>

#include <gtest/gtest.h>

namespace taskseq::model {
namespace {

std::string Nested(int depth) {
  std::string xml;
  for (int i = 0; i < depth; ++i) xml += "<a>";
  for (int i = 0; i < depth; ++i) xml += "</a>";
  return xml;
}

TEST(XmlNestingTest, DeeperThanTheBoundIsRefusedNamingWhere) {
  EXPECT_TRUE(CheckXmlNesting(Nested(100), "urdf").ok());
  const absl::Status deep = CheckXmlNesting(Nested(101), "urdf");
  EXPECT_EQ(deep.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(deep.message(), "urdf: elements nest more than 100 deep (at byte 300)");
  // 60,000 deep once overflowed TinyXML's stack; the scan is a loop.
  EXPECT_FALSE(CheckXmlNesting(Nested(60000), "urdf").ok());
}

TEST(XmlNestingTest, SiblingsEmptyElementsCommentsAndQuotedAnglesDoNotNest) {
  std::string xml = "<?xml version='1.0'?><!DOCTYPE robot><robot name='a>b'>";
  for (int i = 0; i < 1000; ++i) {
    xml += "<link name=\"l\"><collision/><!-- <a><a><a> --><![CDATA[<b><b>]]></link>";
  }
  xml += "</robot>";
  EXPECT_TRUE(CheckXmlNesting(xml, "urdf", 2).ok());
  EXPECT_FALSE(CheckXmlNesting("<robot><link><visual/></link></robot>", "urdf", 1).ok());
}

TEST(XmlNestingTest, BrokenTextIsLeftForTheParser) {
  EXPECT_TRUE(CheckXmlNesting("<robot name='unterminated", "urdf").ok());
  EXPECT_TRUE(CheckXmlNesting("no tags at all", "urdf").ok());
  EXPECT_TRUE(CheckXmlNesting("", "urdf").ok());
  EXPECT_TRUE(CheckXmlNesting("<", "urdf").ok());
}

}  // namespace
}  // namespace taskseq::model
