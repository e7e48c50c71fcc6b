// Hostile JSON text in any input: depth, size, syntax, number range, file kind.
#include "hostile.hpp"

namespace cdpr::hostile {

std::vector<Case> json_cases() {
  const std::string& sim = kSim;
  return {
      {"DeepRobotName",
       files({{"r.json",
               [] {
                 std::string t = robot_with("/name", "DEEP");
                 return t.replace(t.find("\"DEEP\""), 6, nested(60000));
               }()}}),
       "robot r.json",
       {"r.json", "line", "deeper than 64"}},
      {"DeepScenario",
       files({{"scen.json", "{\"description\": " + nested(60000) + "}"}}),
       sim,
       {"scen.json", "line 1", "deeper than 64"}},
      {"DeepSpecNotesList",
       files({{"spec.json",
               "{\"name\": \"x\", \"base\": {},\n\"report_notes\": " + nested(60000) + "}"}}),
       "study spec.json --list",
       {"spec.json", "line 2", "deeper than 64"}},
      {"DeepSpecObjects",
       files({{"spec.json", "{\"base\": " +
                                [] {
                                  std::string s;
                                  for (int i = 0; i < 1000; ++i) s += "{\"a\": ";
                                  return s + "1" + std::string(1000, '}');
                                }() +
                                "}"}}),
       "study spec.json",
       {"spec.json", "deeper than 64"}},
      {"DeepEstimates",
       files({{"scen.json", scenario({{"controller", {{"model", {{"identified", "est.json"}}}}}})},
              {"est.json", "{\"model\": " + nested(100) + "}"}}),
       sim,
       {"est.json", "deeper than 64"}},
      {"HugeJson",
       [](const fs::path& d) { sparse(d / "big.json", 300ull << 20); },
       "robot big.json",
       {"big.json", "314572800 bytes", "268435456"}},
      {"TruncatedRobot",
       files({{"r.json", read_file(kRobotFile).substr(0, 300)}}),
       "robot r.json",
       {"r.json", "invalid JSON", "line"}},
      {"ScenarioSyntax",
       files({{"scen.json", "{\n\"robot\": \"robot.json\",\n\"x\": ]\n}"}}),
       sim,
       {"scen.json", "line 3", "invalid JSON"}},
      {"NumberOverflow",
       files({{"scen.json", scenario().replace(0, 1, "{\"seed\": 1e999,")}}),
       sim,
       {"scen.json", "1e999"}},
      {"RobotFifo",
       [](const fs::path& d) { fifo(d / "r.json"); },
       "robot r.json",
       {"r.json", "not a regular file"}},
      {"SpecFifo",
       [](const fs::path& d) { fifo(d / "s.json"); },
       "study s.json --list",
       {"s.json", "not a regular file"}},
  };
}

}  // namespace cdpr::hostile
