#include "core/model/collada_check.h"

#include <map>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "absl/strings/str_replace.h"
#include "core/model/mesh_loader.h"
#include "core/model/urdf_model.h"

namespace taskseq::model {
namespace {

using ::testing::HasSubstr;

// One triangle, as an exporter writes it.
constexpr char kTriangle[] = R"(<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <library_geometries><geometry id="g"><mesh>
  <source id="p"><float_array id="pa" count="9">0 0 0 0.1 0 0 0 0.1 1e-3</float_array>
   <technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/>
   <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common>
  </source>
  <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
  <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node>
 </visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";

std::string With(const std::string& from, const std::string& to) {
  return absl::StrReplaceAll(kTriangle, {{from, to}});
}

TEST(ColladaCheckTest, AWellFormedFileLoads) {
  EXPECT_TRUE(CheckColladaNumbers(kTriangle, "mesh 't.dae'").ok());
  const auto mesh = ParseMesh({"t.dae", "dae", kTriangle}, Eigen::Vector3d::Ones());
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ((*mesh)->triangles.size(), 1u);
}

TEST(ColladaCheckTest, AWordInANumberListIsRefusedBeforeAssimpSeesIt) {
  // This one made assimp allocate until memory ran out (fuzz_robot_upload).
  const auto word =
      ParseMesh({"t.dae", "dae", With("<p>0 1 2</p>", "<p>arm 2</p>")}, Eigen::Vector3d::Ones());
  EXPECT_EQ(word.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(word.status().message(), HasSubstr("mesh 't.dae': <p> holds 'arm', not a number"));
  EXPECT_THAT(CheckColladaNumbers(With("0.1 1e-3", "0.1 x"), "m").message(),
              HasSubstr("<float_array> holds 'x'"));
  EXPECT_THAT(CheckColladaNumbers(With("<p>0 1 2</p>", "<p>0 1 2.5</p>"), "m").message(),
              HasSubstr("<p> holds '2.5'"));
}

TEST(ColladaCheckTest, CountsMustAgreeWithWhatTheFileHolds) {
  struct Edit {
    std::string from, to, refusal;
  };
  const std::vector<Edit> edits = {
      // count="0", and no count, made assimp read through a null pointer (fuzz_robot_upload).
      {"count=\"9\"", "count=\"0\"", "<float_array count='0'> holds 9 entries"},
      {" count=\"9\"", "", "<float_array> has no count"},
      {"count=\"9\"", "count=\"1000000000000\"",
       "<float_array count='1000000000000'> holds 9 entries"},
      {"count=\"3\" stride", "count=\"4\" stride", "<accessor source='pa'> reads past its 9"},
      // The last element's first value is inside, its other two past the end.
      {"count=\"3\" stride=\"3\"", "count=\"3\" stride=\"3\" offset=\"1\"",
       "<accessor source='pa'> reads past its 9"},
      {"source=\"#pa\"", "source=\"#nope\"", "<accessor source='nope'> names no array"},
      {"stride=\"3\"", "stride=\"-3\"", "stride='-3'"},
      {"count=\"1\"", "count=\"one\"", "<triangles count='one'>"},
      {"count=\"1\"", "count=\"100\"",
       "<triangles count='100'> is not a count of at most the 12 numbers"},
  };
  for (const Edit& edit : edits) {
    const absl::Status status = CheckColladaNumbers(With(edit.from, edit.to), "m");
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << edit.to;
    EXPECT_THAT(status.message(), HasSubstr(edit.refusal));
  }
}

TEST(ColladaCheckTest, MalformedOrDeepXmlIsRefused) {
  EXPECT_THAT(CheckColladaNumbers("<COLLADA><mesh></COLLADA>", "m").message(),
              HasSubstr("m: malformed XML"));
  std::string deep;
  for (int i = 0; i < 200; ++i) deep += "<n>";
  EXPECT_THAT(CheckColladaNumbers(deep, "m").message(), HasSubstr("nest more than 100 deep"));
}

TEST(ColladaCheckTest, OnlyTheFormatsRobotsUseAreRead) {
  EXPECT_TRUE(IsSupportedMeshFormat("STL"));
  EXPECT_TRUE(IsSupportedMeshFormat("obj"));
  EXPECT_TRUE(IsSupportedMeshFormat("dae"));
  // An OFF file with a face past its vertices aborted the process inside assimp.
  const auto off =
      ParseMesh({"t.off", "off", "OFF\n4 2 0\n0 0 0\n0 0 1 2\n3 0 1 3\n"}, Eigen::Vector3d::Ones());
  EXPECT_EQ(off.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(off.status().message(),
              HasSubstr("format 'off' is not read (STL, COLLADA .dae, OBJ)"));
  EXPECT_FALSE(IsSupportedMeshFormat("ply"));
}

TEST(ColladaCheckTest, AServerReadsColladaOnlyWhenTold) {
  const std::string urdf =
      "<robot name='r'><link name='base'/><link name='l1'><collision><geometry>"
      "<mesh filename='t.dae'/></geometry></collision></link><joint name='j1' type='revolute'>"
      "<parent link='base'/><child link='l1'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
  const InMemoryMeshSource meshes(std::map<std::string, std::string>{{"t.dae", kTriangle}});
  UrdfOptions options{"", "l1", "", /*read_collada=*/true};
  const auto read = LoadUrdf(urdf, meshes, options);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->num_triangles, 1);
  options.read_collada = false;
  const auto refused = LoadUrdf(urdf, meshes, options);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(),
              HasSubstr("link 'l1': collision[0]: mesh 't.dae': COLLADA collision meshes are not "
                        "read here"));
}

}  // namespace
}  // namespace taskseq::model
