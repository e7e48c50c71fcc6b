// Hostile input to `cdpr setup`, `cdpr check` and `cdpr robot import --from caspr`: options,
// robot files, scenario or spec files, output paths and CASPR model folders.
#include "hostile.hpp"

namespace cdpr::hostile {

namespace {

// The real robot with its frame and frame anchors scaled by `k` (no path of the helix's shape
// fits a frame that large within the tension bounds).
std::string robot_scaled(double k) {
  json r = robot();
  for (auto& v : r["frame"]) v = v.get<double>() * k;
  for (auto& c : r["cables"])
    for (auto& x : c["frame_anchor_m"]) x = x.get<double>() * k;
  return r.dump(2);
}

std::function<void(const fs::path&)> unedited_caspr_model() {
  return caspr_model([](std::string&, std::string&) {});
}

void replace_first(std::string& s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
}

// The first cable's platform attachment (<link>1</link>) moved to another link.
void first_cable_on_link(std::string& cables, const std::string& link) {
  replace_first(cables, "<link>1</link>", "<link>" + link + "</link>");
}

// The first cable repeated `n` times (named c0, c1, ...) as the only cables of the set.
std::string n_cables(std::string cables, int n) {
  const std::size_t a = cables.find("<cable_ideal");
  const std::string end = "</cable_ideal>";
  const std::size_t b = cables.find(end) + end.size();
  std::string one = cables.substr(a, b - a), all;
  for (int k = 0; k < n; ++k) {
    std::string c = one;
    replace_first(c, "name=\"1\"", "name=\"c" + std::to_string(k) + "\"");
    all += c;
  }
  return cables.substr(0, a) + all + cables.substr(cables.find("</cable_set>"));
}

const std::string kSetup = "setup robot.json --quiet ";
const std::string kImport = "robot import --from caspr m --out r.json";

}  // namespace

std::vector<Case> setup_cases() {
  const std::string truncated = read_file(kRobotFile).substr(0, 300);
  return {
      // `cdpr setup`: the command line.
      {"SetupNoOut", files({}), "setup robot.json", {"--out", "required"}, kUsageError},
      {"SetupNoRobot", files({}), "setup --out s.json", {"ROBOT.json", "required"}, kUsageError},
      {"SetupUnknownOption",
       files({}),
       kSetup + "--out s.json --gains 2",
       {"not expected", "--gains"},
       kUsageError},
      {"SetupTwoRobots",
       files({}),
       "setup robot.json other.json --out s.json",
       {"not expected", "other.json"},
       kUsageError},
      {"SetupTrajectoryUnknown",
       files({}),
       kSetup + "--out s.json --trajectory circle",
       {"--trajectory", "helix, hold or point_to_point", "\"circle\""},
       kUsageError},
      // A scenario's trajectory type that setup does not write.
      {"SetupTrajectoryCsv",
       files({}),
       kSetup + "--out s.json --trajectory csv",
       {"--trajectory", "helix, hold or point_to_point", "\"csv\""},
       kUsageError},
      {"SetupTrajectoryNoValue",
       files({}),
       kSetup + "--out s.json --trajectory",
       {"--trajectory", "missing"},
       kUsageError},
      {"SetupControllerUnknown",
       files({}),
       kSetup + "--out s.json --controller pid",
       {"--controller", "expected one of", "\"integrated\"", "\"pid\""},
       kUsageError},
      {"SetupControllerEmpty",
       files({}),
       kSetup + "--out s.json --controller ''",
       {"--controller", "expected one of", "got \"\""},
       kUsageError},
      // The robot file.
      {"SetupRobotMissing",
       files({}),
       "setup absent.json --out s.json",
       {"ROBOT.json", "absent.json", "does not exist"},
       kUsageError},
      {"SetupRobotIsFolder",
       with_obstacles(),
       "setup adir --out s.json",
       {"ROBOT.json", "adir", "directory"},
       kUsageError},
      {"SetupRobotFifo",
       [](const fs::path& d) { fifo(d / "r.json"); },
       "setup r.json --out s.json",
       {"r.json", "not a regular file"}},
      {"SetupRobotTruncated",
       files({{"r.json", truncated}}),
       "setup r.json --out s.json",
       {"r.json", "invalid JSON", "line"}},
      {"SetupRobotMassNegative",
       files({{"r.json", robot_with("/platform/mass_kg", -1)}}),
       "setup r.json --out s.json",
       {"r.json", "mass_kg", "-1"}},
      {"SetupRobotIsScenario",
       files({{"scen.json", scenario()}}),
       "setup scen.json --out s.json",
       {"scen.json", "unknown field", "expected one of"}},
      // Valid robots setup can make no scenario for: the error names the robot file.
      {"SetupRobotCannotHold",
       files({{"r.json", robot_with("/tension_N", {{"min", 0}, {"max", 1}})}}),
       "setup r.json --out s.json",
       {"r.json: setup", "holds its platform neither at home nor"}},
      {"SetupNoPathFits",
       files({{"r.json", robot_scaled(1e5)}}),
       "setup r.json --out s.json",
       {"r.json: setup", "no helix", "fits the robot's feasible workspace"}},
      // --out: checked before the robot is read (r.json is truncated, its error comes later).
      {"SetupOutIsFolder",
       with_obstacles({{"r.json", truncated}}),
       "setup r.json --out adir",
       {"--out", "\"adir\"", "expected a file", "existing folder"},
       kUsageError},
      {"SetupOutUnderFile",
       with_obstacles({{"r.json", truncated}}),
       "setup r.json --out afile/s.json",
       {"--out", "\"afile/s.json\"", "cannot make the folder \"afile\""},
       kUsageError},
      {"SetupOutReadOnly",
       with_obstacles({{"r.json", truncated}}),
       "setup r.json --out /proc/self/s.json",
       {"--out", "\"/proc/self/s.json\"", "cannot create a file in \"/proc/self\""},
       kUsageError},
      {"SetupOutEmpty",
       files({}),
       "setup robot.json --out ''",
       {"--out", "\"\"", "expected a file name"},
       kUsageError},
      // The scenario written over its own robot file (by another name) would destroy it.
      {"SetupOutIsTheRobot",
       files({}),
       "setup robot.json --out ./robot.json",
       {"--out", "\"./robot.json\"", "expected a new file", "the input robot file \"robot.json\""},
       kUsageError},
      {"SetupOutNonUtf8",
       files({}),
       "setup robot.json --out \"$(printf 's\\377.json')\"",
       {"--out", "not valid UTF-8", "\\xFF"},
       kUsageError},

      // `cdpr check`: the command line and the file's kind.
      {"CheckNoFile", files({}), "check", {"FILE", "required"}, kUsageError},
      {"CheckMissing",
       files({}),
       "check absent.json",
       {"FILE", "absent.json", "does not exist"},
       kUsageError},
      {"CheckFolder", with_obstacles(), "check adir", {"FILE", "adir", "directory"}, kUsageError},
      {"CheckUnknownOption",
       with_obstacles(),
       "check scen.json --fix",
       {"not expected", "--fix"},
       kUsageError},
      {"CheckTwoFiles",
       with_obstacles(),
       "check scen.json scen.json",
       {"not expected", "scen.json"},
       kUsageError},
      // A FIFO blocked the kind sniffing's open (the case ended at the 20 s guard).
      {"CheckFifo",
       [](const fs::path& d) { fifo(d / "f.json"); },
       "check f.json",
       {"f.json", "not a regular file"}},
      {"CheckDevZero", files({}), "check /dev/zero", {"/dev/zero", "not a regular file"}},
      {"CheckHuge",
       [](const fs::path& d) { sparse(d / "big.json", 300ull << 20); },
       "check big.json",
       {"big.json", "314572800 bytes", "268435456"}},
      {"CheckDeep",
       files({{"deep.json", "{\"description\": " + nested(60000) + "}"}}),
       "check deep.json",
       {"deep.json", "line 1", "deeper than 64"}},
      {"CheckSyntax",
       files({{"c.json", "{\n\"robot\": \"robot.json\",\n\"x\": ]\n}"}}),
       "check c.json",
       {"c.json", "line 3", "invalid JSON"}},
      {"CheckEmptyFile", files({{"c.json", ""}}), "check c.json", {"c.json", "invalid JSON"}},
      {"CheckArray",
       files({{"c.json", "[1, 2]"}}),
       "check c.json",
       {"c.json", "(top level)", "expected an object"}},
      {"CheckRobotFile",
       files({}),
       "check robot.json",
       {"robot.json", "neither a scenario (no \"robot\" field) nor a study spec (no \"base\"",
        "robot file"}},
      {"CheckEmptyObject",
       files({{"c.json", "{}"}}),
       "check c.json",
       {"c.json", "neither a scenario", "nor a study spec"}},
      // A scenario's or spec's content.
      {"CheckScenarioRobotMissing",
       files({{"scen.json", scenario({{"robot", "absent.json"}})}}),
       "check scen.json",
       {"scen.json: robot", "absent.json", "no such robot file"}},
      {"CheckScenarioRobotNumber",
       files({{"scen.json", scenario({{"robot", 5}})}}),
       "check scen.json",
       {"scen.json", "robot", "expected a robot file name or a robot object", "a number"}},
      {"CheckScenarioStepNegative",
       files({{"scen.json", scenario({{"simulator", {{"dt_s", -1}}}})}}),
       "check scen.json",
       {"scen.json", "simulator", "dt_s", "expected a positive step"}},
      {"CheckSpecBaseNumber",
       files({{"spec.json", "{\"name\": \"x\", \"base\": 3}"}}),
       "check spec.json",
       {"spec.json", "base", "expected an object", "a number"}},
      {"CheckSpecRobotMissing",
       files({{"spec.json", study({{"base", {{"robot", "absent.json"}}}})}}),
       "check spec.json",
       {"spec.json", "robot", "absent.json", "no such robot file"}},

      // `cdpr robot import --from caspr`: the command line.
      {"CasprImportNoFrom",
       unedited_caspr_model(),
       "robot import m --out r.json",
       {"--from", "required"},
       kUsageError},
      {"CasprImportNoOut",
       unedited_caspr_model(),
       "robot import --from caspr m",
       {"--out", "required"},
       kUsageError},
      {"CasprImportNoModelDir",
       unedited_caspr_model(),
       "robot import --from caspr --out r.json",
       {"MODEL_DIR", "required"},
       kUsageError},
      {"CasprImportUnknownOption",
       unedited_caspr_model(),
       kImport + " --scale 2",
       {"not expected", "--scale"},
       kUsageError},
      // An empty value silently meant the default.
      {"CasprImportNameEmpty",
       unedited_caspr_model(),
       kImport + " --name ''",
       {"--name", "non-empty", "got \"\""},
       kUsageError},
      {"CasprImportCableSetEmpty",
       unedited_caspr_model(),
       kImport + " --cable-set ''",
       {"--cable-set", "non-empty", "got \"\""},
       kUsageError},
      // The model folder.
      {"CasprImportMissingFolder",
       files({}),
       "robot import --from caspr absent --out r.json",
       {"MODEL_DIR", "absent", "does not exist"},
       kUsageError},
      {"CasprImportFolderIsFile",
       unedited_caspr_model(),
       "robot import --from caspr afile --out r.json",
       {"MODEL_DIR", "afile", "file"},
       kUsageError},
      {"CasprImportNoXml",
       [](const fs::path& d) { fs::create_directories(d / "m"); },
       kImport,
       {"m", "expected one *_bodies.xml file, found 0"}},
      {"CasprImportNoBodiesFile",
       caspr_model([](std::string& b, std::string&) { b.clear(); }),
       kImport,
       {"m", "expected one *_bodies.xml file, found 0"}},
      {"CasprImportTwoBodiesFiles",
       [](const fs::path& d) {
         unedited_caspr_model()(d);
         fs::copy_file(d / "m/MACARM_bodies.xml", d / "m/OTHER_bodies.xml");
       },
       kImport,
       {"m", "expected one *_bodies.xml file, found 2"}},
      // --out: checked before the model is read; the model's own files are inputs.
      {"CasprImportOutIsModelFile",
       unedited_caspr_model(),
       "robot import --from caspr m --out m/MACARM_bodies.xml",
       {"--out", "\"m/MACARM_bodies.xml\"", "expected a new file", "the input model file"},
       kUsageError},
      {"CasprImportOutIsFolder",
       unedited_caspr_model(),
       "robot import --from caspr m --out m",
       {"--out", "\"m\"", "expected a file", "existing folder"},
       kUsageError},
      {"CasprImportOutUnderFile",
       caspr_model([](std::string& b, std::string&) { b = "not XML"; }),
       "robot import --from caspr m --out afile/r.json",
       {"--out", "\"afile/r.json\"", "cannot make the folder \"afile\""},
       kUsageError},
      // Malformed XML.
      {"CasprImportNotXml",
       caspr_model([](std::string& b, std::string&) { b = "hello"; }),
       kImport,
       {"m/MACARM_bodies.xml", "not readable XML"}},
      {"CasprImportBlankXml",
       caspr_model([](std::string& b, std::string&) { b = " \n"; }),
       kImport,
       {"m/MACARM_bodies.xml", "not readable XML", "EMPTY_DOCUMENT"}},
      {"CasprImportDeepXml",
       caspr_model([](std::string& b, std::string&) {
         b = "<bodies_system>";
         for (int i = 0; i < 100000; ++i) b += "<a>";
         for (int i = 0; i < 100000; ++i) b += "</a>";
         b += "</bodies_system>";
       }),
       kImport,
       {"m/MACARM_bodies.xml", "not readable XML", "too deep"}},
      {"CasprImportBodiesWrongRoot",
       caspr_model([](std::string& b, std::string&) { b = "<robot/>"; }),
       kImport,
       {"m/MACARM_bodies.xml", "line 1", "expected the root element <bodies_system>"}},
      {"CasprImportCablesWrongRoot",
       caspr_model([](std::string&, std::string& c) { c = "<bodies_system/>"; }),
       kImport,
       {"m/MACARM_cables.xml", "expected the root element <cables>"}},
      {"CasprImportNoMass",
       caspr_model([](std::string& b, std::string&) { replace_first(b, "<mass>1</mass>", ""); }),
       kImport,
       {"m/MACARM_bodies.xml", "line 9", "<physical> has no <mass>"}},
      {"CasprImportInertiaRefUnknown",
       caspr_model([](std::string& b, std::string&) {
         replace_first(b, "<inertia ref=\"com\">", "<inertia ref=\"body\">");
       }),
       kImport,
       {"m/MACARM_bodies.xml", "<inertia ref=\"body\">", "expected ref \"com\" or \"joint\""}},
      {"CasprImportForceMaxNan",
       caspr_model([](std::string&, std::string& c) {
         replace_first(c, "<force_max>310</force_max>", "<force_max>nan</force_max>");
       }),
       kImport,
       {"m/MACARM_cables.xml", "line 10", "<force_max>", "\"nan\""}},
      {"CasprImportAttachmentReferenceUnknown",
       caspr_model([](std::string&, std::string& c) {
         replace_first(c, "attachment_reference=\"com\"", "attachment_reference=\"world\"");
       }),
       kImport,
       {"m/MACARM_cables.xml", "cable \"1\"", "\"world\"", "expected \"joint\" or \"com\""}},
      {"CasprImportLinkNotANumber",
       caspr_model([](std::string&, std::string& c) { first_cable_on_link(c, "one"); }),
       kImport,
       {"m/MACARM_cables.xml", "line 18", "<link>", "\"one\""}},
      // Models the robot format cannot represent: refused with the reason, exit status 4.
      {"CasprImportTwoLinks",
       caspr_model([](std::string& b, std::string&) {
         const std::size_t a = b.find("<link_rigid");
         const std::string end = "</link_rigid>";
         const std::size_t e = b.find(end) + end.size();
         b.insert(e, b.substr(a, e - a));
       }),
       kImport,
       {"refused", "m:", "2 links in <links>", "one rigid platform"},
       4},
      {"CasprImportNoLinks",
       caspr_model([](std::string& b, std::string&) {
         b.erase(b.find("<link_rigid"), b.find("</links>") - b.find("<link_rigid"));
       }),
       kImport,
       {"refused", "0 links in <links>"},
       4},
      {"CasprImportJointNotSpatial",
       caspr_model([](std::string& b, std::string&) {
         replace_first(b, "type=\"SPATIAL_EULER_XYZ\"", "type=\"R_X\"");
       }),
       kImport,
       {"refused", "joint type \"R_X\"", "SPATIAL_*"},
       4},
      // A cable routed to a link other than the platform, or twice to the base.
      {"CasprImportCableToLink2",
       caspr_model([](std::string&, std::string& c) { first_cable_on_link(c, "2"); }),
       kImport,
       {"refused", "cable \"1\"", "on links 0 and 2", "one on the platform (link 1)"},
       4},
      {"CasprImportCableTwiceOnBase",
       caspr_model([](std::string&, std::string& c) { first_cable_on_link(c, "0"); }),
       kImport,
       {"refused", "cable \"1\"", "on links 0 and 0", "one on the base (link 0)"},
       4},
      {"CasprImportCableToFractionalLink",
       caspr_model([](std::string&, std::string& c) { first_cable_on_link(c, "1.5"); }),
       kImport,
       {"refused", "cable \"1\"", "on links 0 and 1.5"},
       4},
      {"CasprImportCableNotIdeal",
       caspr_model([](std::string&, std::string& c) {
         replace_first(c, "<cable_ideal name=\"1\"", "<cable_elastic name=\"1\"");
         replace_first(c, "</cable_ideal>", "</cable_elastic>");
       }),
       kImport,
       {"refused", "cable \"1\"", "<cable_elastic>", "<cable_ideal>"},
       4},
      {"CasprImportTooManyCables",
       caspr_model([](std::string&, std::string& c) { c = n_cables(c, 20); }),
       kImport,
       {"refused", "20 cables", "7 to 12"},
       4},
      {"CasprImportTooFewCables",
       caspr_model([](std::string&, std::string& c) { c = n_cables(c, 3); }),
       kImport,
       {"refused", "3 cables", "7 to 12"},
       4},
      {"CasprImportMassNegative",
       caspr_model([](std::string& b, std::string&) {
         replace_first(b, "<mass>1</mass>", "<mass>-1</mass>");
       }),
       kImport,
       {"refused", "m:", "platform.mass_kg", "positive mass", "-1"},
       4},
  };
}

}  // namespace cdpr::hostile
