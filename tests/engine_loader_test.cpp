// Loading characters and scenes, and the errors a user gets for broken files.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "engine/asset_error.h"
#include "engine/character_def.h"
#include "engine/json_fields.h"
#include "engine/scene_def.h"

using namespace sparring;
using nlohmann::json;

namespace {

json boxerJson() { return json::parse(JsonField::readFile(assetPath("characters/boxer.json"))); }

// Parses a modified boxer and returns the error, failing if there is none.
AssetError errorFor(const json& doc) {
  try {
    parseCharacter(doc.dump(), "broken.json");
  } catch (const AssetError& e) {
    return e;
  }
  FAIL("expected an AssetError");
  throw;  // unreachable
}

void expectError(const json& doc, const std::string& field, const std::string& problemPart) {
  AssetError e = errorFor(doc);
  INFO(e.what());
  CHECK(e.file() == "broken.json");
  CHECK(e.field() == field);
  CHECK(e.problem().find(problemPart) != std::string::npos);
  CHECK(std::string(e.what()).find("broken.json") == 0);
}

}  // namespace

TEST_CASE("the shipped boxer is the seed paper's 9-bone, 16-DOF upper body", "[loader]") {
  CharacterDef c = loadCharacter(assetPath("characters/boxer.json"));
  CHECK(c.bones.size() == 9);
  CHECK(c.dofCount() == 16);
  CHECK(c.rootAnchored);
  CHECK(c.bones[c.rootBone].name == "pelvis");
  int balls = 0, hinges = 0;
  for (const auto& j : c.joints) (j.type == JointType::Ball ? balls : hinges) += 1;
  CHECK(balls == 4);
  CHECK(hinges == 4);
  CHECK(c.effectorIndex("hand_l") >= 0);
  CHECK(c.effectorIndex("hand_r") >= 0);
  CHECK(c.readyPose.size() == 16);
  CHECK(c.totalMass() > 50);
  CHECK(c.totalMass() < 70);
  // Adjacent bones never collide; the hands may hit the own head.
  CHECK_FALSE(c.bonesCollide(c.boneIndex("forearm_l"), c.boneIndex("hand_l")));
  CHECK(c.bonesCollide(c.boneIndex("hand_l"), c.boneIndex("head")));
}

TEST_CASE("the free-root critter and the scenes load", "[loader]") {
  CharacterDef critter = loadCharacter(assetPath("characters/critter.json"));
  CHECK_FALSE(critter.rootAnchored);
  CHECK(critter.dofCount() == 8);
  SceneDef ring = loadScene(assetPath("scenes/ring.json"));
  REQUIRE(ring.characters.size() == 2);
  CHECK(ring.characters[0].name == "red");
  CHECK(ring.characters[1].def.dofCount() == 16);
  CHECK(ring.timestep == Approx(1.0 / 60.0));
  CHECK(loadScene(assetPath("scenes/field.json")).characters.size() == 1);
}

TEST_CASE("malformed characters name the file, the field and the problem", "[loader]") {
  json doc = boxerJson();

  SECTION("missing field") {
    doc["bones"][2].erase("mass");
    expectError(doc, "bones[2].mass", "missing required field");
  }
  SECTION("mistyped field") {
    doc["bones"][1]["mass"] = "heavy";
    expectError(doc, "bones[1].mass", "expected a number, found string");
  }
  SECTION("unknown shape") {
    doc["bones"][0]["shape"]["type"] = "cone";
    expectError(doc, "bones[0].shape.type", "unknown shape type 'cone'");
  }
  SECTION("unknown joint type") {
    doc["joints"][0]["type"] = "slider";
    expectError(doc, "joints[0].type", "unknown joint type 'slider'");
  }
  SECTION("joint naming a missing bone") {
    doc["joints"][1]["child"] = "tail";
    expectError(doc, "joints[1].child", "no bone named 'tail'");
  }
  SECTION("non-positive mass") {
    doc["bones"][3]["mass"] = 0;
    expectError(doc, "bones[3].mass", "must be positive");
  }
  SECTION("non-positive size") {
    doc["bones"][0]["shape"]["size"] = {0.2, -0.1, 0.1};
    expectError(doc, "bones[0].shape.size", "every edge length must be positive");
  }
  SECTION("negative radius") {
    doc["bones"][2]["shape"]["radius"] = -0.1;
    expectError(doc, "bones[2].shape.radius", "must be positive");
  }
  SECTION("min greater than max") {
    doc["joints"][3]["limits_deg"][0] = {90, 10};
    expectError(doc, "joints[3].limits_deg[0]", "min is greater than max");
  }
  SECTION("duplicate bone names") {
    doc["bones"][4]["name"] = "torso";
    expectError(doc, "bones[4].name", "duplicate bone name 'torso'");
  }
  SECTION("duplicate joint names") {
    doc["joints"][2]["name"] = "waist";
    expectError(doc, "joints[2].name", "duplicate joint name 'waist'");
  }
  SECTION("a bone with two parents is not a tree") {
    doc["joints"][2]["child"] = "head";  // the neck already owns the head
    expectError(doc, "joints[2].child", "already has a parent joint");
  }
  SECTION("a disconnected bone is not a tree") {
    doc["joints"].erase(1);  // the neck: the head floats free
    AssetError e = errorFor(doc);
    CHECK(e.field() == "joints");
    CHECK(e.problem().find("'head' is not connected to the root") != std::string::npos);
  }
  SECTION("unknown field") {
    doc["bones"][0]["colour"] = "red";
    expectError(doc, "bones[0].colour", "unknown field");
  }
  SECTION("wrong number of axes") {
    doc["joints"][0]["axes"].erase(2);
    expectError(doc, "joints[0].axes", "needs 3 axes, found 2");
  }
  SECTION("ready pose outside the limits") {
    doc["ready_pose_deg"]["elbow_l"] = {170};
    expectError(doc, "ready_pose_deg.elbow_l", "outside the joint's limits");
  }
  SECTION("wrong format tag") {
    doc["format"] = "something-else";
    expectError(doc, "format", "expected \"sparring-character\"");
  }
}

TEST_CASE("broken JSON and missing files are reported, not crashed on", "[loader]") {
  try {
    parseCharacter("{\n  \"format\": \"sparring-character\",\n  \"bones\": [1, 2,\n}", "syntax.json");
    FAIL("expected an error");
  } catch (const AssetError& e) {
    CHECK(e.file() == "syntax.json");
    CHECK(e.problem().find("not valid JSON") != std::string::npos);
    CHECK(e.problem().find("line 4") != std::string::npos);
  }
  CHECK_THROWS_AS(loadCharacter("/nonexistent/boxer.json"), AssetError);
  CHECK_THROWS_WITH(loadCharacter("/nonexistent/boxer.json"), Catch::Contains("/nonexistent/boxer.json: cannot open file"));
  CHECK_THROWS_AS(parseCharacter("[]", "array.json"), AssetError);
  CHECK_THROWS_AS(parseCharacter("", "empty.json"), AssetError);
}

TEST_CASE("malformed scenes name the field", "[loader]") {
  json scene = json::parse(JsonField::readFile(assetPath("scenes/ring.json")));
  const std::string dir = assetPath("scenes");
  SECTION("missing character asset") {
    scene["characters"][1]["asset"] = "../characters/nobody.json";
    try {
      parseScene(scene.dump(), "ring.json", dir);
      FAIL("expected an error");
    } catch (const AssetError& e) {
      CHECK(e.field() == "characters[1].asset");
      CHECK(e.problem().find("nobody.json") != std::string::npos);
    }
  }
  SECTION("a broken character inside a scene names the character's file") {
    // Errors inside the character file name that file, not the scene.
    scene["characters"][0]["asset"] = "ring.json";
    CHECK_THROWS_WITH(parseScene(scene.dump(), "ring.json", dir), Catch::Contains("ring.json: format"));
  }
  SECTION("absurd physics rate") {
    scene["rate_hz"] = 5;
    CHECK_THROWS_WITH(parseScene(scene.dump(), "ring.json", dir), Catch::Contains("rate_hz: physics rate must be"));
  }
  SECTION("duplicate character names") {
    scene["characters"][1]["name"] = "red";
    CHECK_THROWS_WITH(parseScene(scene.dump(), "ring.json", dir), Catch::Contains("characters[1].name: duplicate"));
  }
}
