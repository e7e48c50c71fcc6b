// Hostile robot fields: geometry, limits, pulleys, winches, cable models.
#include "hostile.hpp"

namespace cdpr::hostile {

namespace {

void replace_first(std::string& s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
}

const std::string kImport = "robot import --from caspr m --out r.json";

}  // namespace

std::vector<Case> robot_cases() {
  return {
      {"RobotNotesNotStrings",
       files({{"r.json", robot_with("/notes", {"a note", 1})}}),
       "robot r.json",
       {"r.json", "notes[1]", "expected a string"}},
      {"CasprImportTruncatedXml",
       caspr_model([](std::string& b, std::string&) { b.resize(b.size() / 2); }),
       kImport,
       {"MACARM_bodies.xml", "not readable XML"}},
      {"CasprImportNoCablesFile",
       caspr_model([](std::string&, std::string& c) { c.clear(); }),
       kImport,
       {"m", "expected one *_cables.xml file, found 0"}},
      {"CasprImportMassNotANumber",
       caspr_model([](std::string& b, std::string&) {
         replace_first(b, "<mass>1</mass>", "<mass>heavy</mass>");
       }),
       kImport,
       {"m/MACARM_bodies.xml", "line 10", "<mass>", "heavy"}},
      {"CasprImportAnchorTwoNumbers",
       caspr_model([](std::string&, std::string& c) {
         replace_first(c, "<location>0 0 2.34</location>", "<location>0 2.34</location>");
       }),
       kImport,
       {"MACARM_cables.xml", "<location>", "3 numbers"}},
      {"CasprImportCableThroughThreePoints",
       caspr_model([](std::string&, std::string& c) {
         replace_first(c, "</attachments>",
                       "<attachment><link>0</link><location>1 1 1</location></attachment>"
                       "</attachments>");
       }),
       kImport,
       {"refused", "cable \"1\"", "3 attachments"},
       4},
      {"CasprImportUnknownCableSet",
       caspr_model([](std::string&, std::string&) {}),
       kImport + " --cable-set nope",
       {"MACARM_cables.xml", "no <cable_set id=\"nope\">"}},
      {"CasprImportCableSetIdNotUtf8",
       caspr_model([](std::string&, std::string& c) {
         replace_first(c, "default_cable_set=\"original\"", "default_cable_set=\"a\xff\"");
         replace_first(c, "id=\"original\"", "id=\"a\xff\"");
       }),
       kImport,
       {"m", "not UTF-8"}},
      {"CasprImportFromUnknownTool",
       caspr_model([](std::string&, std::string&) {}),
       "robot import --from urdf m --out r.json",
       {"--from", "urdf"},
       kUsageError},
      {"RobotAnchorSize",
       files({{"r.json", robot_with("/cables/3/frame_anchor_m", {1, 2})}}),
       "robot r.json",
       {"r.json", "cable 4 (cables[3].frame_anchor_m", "got 2"}},
      {"RobotHalfLengthZero",
       files({{"r.json", robot_with("/frame/half_length_m", 0)}}),
       "robot r.json",
       {"r.json", "frame.half_length_m", "got 0"}},
      {"RobotUnknownField",
       files({{"r.json", robot_with("/platform/masss_kg", 5)}}),
       "robot r.json",
       {"r.json", "platform.masss_kg", "unknown field"}},
      {"RobotAnchorString",
       files({{"r.json", robot_with("/cables/0/platform_anchor_m/1", "x")}}),
       "robot r.json",
       {"r.json", "cable 1 (cables[0].platform_anchor_m[1]", "a string"}},
      {"RobotMassNegative",
       files({{"r.json", robot_with("/platform/mass_kg", -1)}}),
       "robot r.json",
       {"r.json", "mass_kg", "-1"}},
      {"RobotTensionOrder",
       files({{"r.json", robot_with("/tension_N/min", 600)}}),
       "robot r.json",
       {"r.json", "tension_N", "600"}},
      {"RobotHugeMass",
       files({{"r.json", robot_with("/platform/mass_kg", 1e308)}}),
       "robot r.json",
       {"r.json", "mass_kg", "1e+308"}},
      // Pulleys: the axis is normalised without overflow, so a huge axis is a direction and
      // only a zero or near-zero one is refused.
      {"PulleyAxisHugeIsADirection",
       files({{"r.json",
               robot_with("/cables/0/pulley", {{"radius_m", 0.01}, {"axis", {1e308, 1e308, 0}}})}}),
       "robot r.json",
       {},
       0},
      {"PulleyAxisZero",
       files(
           {{"r.json", robot_with("/cables/0/pulley", {{"radius_m", 0.01}, {"axis", {0, 0, 0}}})}}),
       "robot r.json",
       {"r.json", "cable 1 (cables[0].pulley.axis", "non-zero", "[0,0,0]"}},
      {"PulleyAxisTiny",
       files({{"r.json",
               robot_with("/cables/0/pulley", {{"radius_m", 0.01}, {"axis", {1e-13, 0, 0}}})}}),
       "robot r.json",
       {"r.json", "cable 1 (cables[0].pulley.axis", "1e-13"}},
      {"PulleyRadiusNegative",
       files({{"r.json", robot_with("/cables/0/pulley", {{"radius_m", -0.01}})}}),
       "robot r.json",
       {"r.json", "cable 1 (cables[0].pulley.radius_m", ">= 0 m", "-0.01"}},
      {"PulleyRadiusHuge",
       files({{"r.json", robot_with("/cables/0/pulley", {{"radius_m", 1e300}})}}),
       "robot r.json",
       {"r.json", "cable 1 (cables[0].pulley.radius_m", "1e+300"}},
      // Elastic cables.
      {"RobotEAHuge",
       files({{"r.json", robot_with("/cable_EA_N", 1e300)}}),
       "robot r.json",
       {"r.json", "cable_EA_N", "(0, 1e+16] N", "1e+300"}},
      {"RobotEAZero",
       files({{"r.json", robot_with("/cable_EA_N", 0)}}),
       "robot r.json",
       {"r.json", "cable_EA_N", "got 0"}},
      {"RobotDampingNegative",
       files({{"r.json", robot_with("/cable_damping_N_s", -1)}}),
       "robot r.json",
       {"r.json", "cable_damping_N_s", ">= 0", "-1"}},
      // Winches: the raw fields and the values they imply along the cable.
      {"WinchDrumTiny",
       files({{"r.json",
               robot_with("/winch", {{"inertia_kg_m2", 1e-4}, {"drum_radius_m", 1e-300}})}}),
       "robot r.json",
       {"r.json", "winch.drum_radius_m", "drum radius 1e-300 m", "at most 1e+06 1/m"}},
      {"WinchGearHuge",
       files({{"r.json", robot_with("/winch", {{"gear_ratio", 1e300}})}}),
       "robot r.json",
       {"r.json", "winch.drum_radius_m", "gear ratio 1e+300", "at most 1e+06 1/m"}},
      {"WinchReflectedMassHuge",
       files({{"r.json", robot_with("/winch", {{"inertia_kg_m2", 1e300}})}}),
       "robot r.json",
       {"r.json", "winch.inertia_kg_m2", "reflected mass", "4e+302 kg", "at most 1e+06 kg"}},
      {"WinchInertiaNegative",
       files({{"r.json", robot_with("/winch", {{"inertia_kg_m2", -1}})}}),
       "robot r.json",
       {"r.json", "winch.inertia_kg_m2", ">= 0", "-1"}},
      {"WinchViscousOverflows",
       files({{"r.json", robot_with("/winch", {{"viscous_N_m_s", 1e307}})}}),
       "robot r.json",
       {"r.json", "winch.viscous_N_m_s", "not finite", "1e+307"}},
      {"WinchTorqueLimitZero",
       files({{"r.json", robot_with("/winch", {{"torque_limit_N_m", 0}})}}),
       "robot r.json",
       {"r.json", "winch.torque_limit_N_m", "> 0 N m", "got 0"}},
      {"WinchCoulombNegative",
       files({{"r.json", robot_with("/winch", {{"coulomb_N_m", -0.1}})}}),
       "robot r.json",
       {"r.json", "winch.coulomb_N_m", ">= 0", "-0.1"}},
      {"WinchUnknownField",
       files({{"r.json", robot_with("/winch", {{"radius_m", 0.1}})}}),
       "robot r.json",
       {"r.json", "winch.radius_m", "unknown field"}},
      // Per-cable limits.
      {"CableTensionMinNegative",
       files({{"r.json", robot_with("/cables/2/tension_N", {{"min", -5}})}}),
       "robot r.json",
       {"r.json", "cable 3 (cables[2].tension_N.min", ">= 0 N", "-5"}},
      {"CableDiameterZero",
       files({{"r.json", robot_with("/cables/2/diameter_m", 0)}}),
       "robot r.json",
       {"r.json", "cable 3 (cables[2].diameter_m", "> 0 m", "got 0"}},
  };
}

}  // namespace cdpr::hostile
