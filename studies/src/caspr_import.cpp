#include "caspr_import.hpp"

#include <tinyxml2.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <regex>
#include <sstream>
#include <vector>

#include "cdpr/io/input_limits.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cdpr/model/robot_model.hpp"

namespace cdpr::cli {
namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

// Tension bounds of a cable without <force_min> / <force_max> (CASPR requires both, so no
// model of its library needs them; stated in the file's notes when used).
constexpr double kDefaultForceMin_N = 0.0;
constexpr double kDefaultForceMax_N = 1000.0;

std::string g(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

std::string g15(double x) {
  std::ostringstream s;
  s.precision(15);
  s << x;
  return s.str();
}

std::string g3(const Vec3& v) { return "(" + g(v.x()) + ", " + g(v.y()) + ", " + g(v.z()) + ")"; }

// The one file of `dir` whose name ends with `suffix`.
fs::path find_one(const fs::path& dir, const std::string& suffix) {
  std::vector<fs::path> hits;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n.size() > suffix.size() &&
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      hits.push_back(e.path());
  }
  if (hits.size() != 1)
    throw std::runtime_error(dir.string() + ": expected one *" + suffix + " file, found " +
                             std::to_string(hits.size()));
  return hits[0];
}

struct Xml {
  XMLDocument doc;
  std::string file;  // its name, for messages
};

void load(Xml& x, const fs::path& path) {
  x.file = path.string();
  check_input_file(x.file, kMaxJsonFileBytes);
  if (x.doc.LoadFile(path.string().c_str()) != tinyxml2::XML_SUCCESS)
    throw std::runtime_error(path.string() + ": not readable XML: " + x.doc.ErrorStr());
}

[[noreturn]] void malformed(const Xml& x, const XMLElement* e, const std::string& what) {
  throw std::runtime_error(x.file + ": line " + std::to_string(e ? e->GetLineNum() : 0) + ": " +
                           what);
}

const XMLElement* child(const Xml& x, const XMLElement* e, const char* name) {
  const XMLElement* c = e->FirstChildElement(name);
  if (!c) malformed(x, e, std::string("<") + e->Name() + "> has no <" + name + ">");
  return c;
}

// The whitespace-separated finite numbers of an element's text.
std::vector<double> numbers(const Xml& x, const XMLElement* e) {
  std::vector<double> v;
  const char* s = e->GetText() ? e->GetText() : "";
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) {
    double d = 0.0;
    if (!parse_finite_number(tok, d))
      malformed(x, e, std::string("<") + e->Name() + ">: expected numbers, got \"" + s + "\"");
    v.push_back(d);
  }
  return v;
}

double number(const Xml& x, const XMLElement* e) {
  const auto v = numbers(x, e);
  if (v.size() != 1) malformed(x, e, std::string("<") + e->Name() + ">: expected one number");
  return v[0];
}

Vec3 vec3(const Xml& x, const XMLElement* e) {
  const auto v = numbers(x, e);
  if (v.size() != 3) malformed(x, e, std::string("<") + e->Name() + ">: expected 3 numbers");
  return Vec3(v[0], v[1], v[2]);
}

std::vector<double> attr_numbers(const Xml& x, const XMLElement* e, const char* name) {
  const char* a = e->Attribute(name);
  if (!a) return {};
  XMLDocument tmp;
  XMLElement* t = tmp.NewElement(name);
  t->SetText(a);
  tmp.InsertEndChild(t);
  try {
    return numbers(x, t);
  } catch (const std::runtime_error&) {
    malformed(x, e, std::string("attribute ") + name + ": expected numbers, got \"" + a + "\"");
  }
}

// 15 significant digits: the anchors shifted by the home point lose the last bit of CASPR's
// decimals (2.34 - 1.17), which 17 digits would print as noise.
double r15(double x) { return std::stod(g15(x)); }

Json v3(const Vec3& v) { return Json::array({r15(v.x()), r15(v.y()), r15(v.z())}); }

struct Body {
  std::string joint;
  Vec3 home = Vec3::Zero();  // link frame origin at q_initial, in the world frame
  double mass = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia_com = Mat3::Zero();
  std::vector<std::string> notes;
};

Body read_bodies(const Xml& x) {
  const XMLElement* root = x.doc.RootElement();
  if (!root || std::string(root->Name()) != "bodies_system")
    malformed(x, root, "expected the root element <bodies_system>");
  const XMLElement* links = child(x, root, "links");
  std::vector<const XMLElement*> bodies;
  for (const XMLElement* e = links->FirstChildElement(); e; e = e->NextSiblingElement())
    bodies.push_back(e);
  if (bodies.size() != 1)
    throw CasprRefusal(std::to_string(bodies.size()) +
                       " links in <links>: the robot format has one rigid platform");
  const XMLElement* link = bodies[0];
  if (std::string(link->Name()) != "link_rigid")
    throw CasprRefusal(std::string("the link is a <") + link->Name() + ">, not a <link_rigid>");

  Body b;
  const XMLElement* joint = child(x, link, "joint");
  b.joint = joint->Attribute("type") ? joint->Attribute("type") : "";
  // The platform needs all 6 degrees of freedom: SPATIAL_EULER_XYZ (T_XYZ + S_EULER_XYZ), or
  // another SPATIAL_* parametrisation of the same joint (SPATIAL_QUATERNION).
  if (b.joint.rfind("SPATIAL", 0) != 0)
    throw CasprRefusal("joint type \"" + b.joint +
                       "\" is not a 6-degree-of-freedom spatial joint (SPATIAL_*)");

  const XMLElement* parent = child(x, link, "parent");
  if (number(x, child(x, parent, "num")) != 0.0)
    throw CasprRefusal("the link's parent is not the base (link 0)");
  const Vec3 r_parent = vec3(x, child(x, parent, "location"));

  // q_initial: the translation first, then the orientation (Euler angles or a quaternion).
  const std::vector<double> q0 = attr_numbers(x, joint, "q_initial");
  Vec3 t0 = Vec3::Zero();
  if (q0.size() >= 3) t0 = Vec3(q0[0], q0[1], q0[2]);
  bool rotated = false;
  if (b.joint == "SPATIAL_EULER_XYZ") {
    for (std::size_t k = 3; k < q0.size(); ++k) rotated = rotated || q0[k] != 0.0;
  } else if (q0.size() > 3) {
    rotated = true;  // not checked for other parametrisations: noted below
  }
  b.home = r_parent + t0;
  b.notes.push_back(
      "home pose: CASPR's initial pose (parent location + q_initial translation = " + g3(b.home) +
      " m); the frame anchors are CASPR's minus that point, so add it back to get CASPR's "
      "numbers");
  if (rotated)
    b.notes.push_back(
        "q_initial's orientation is not the identity (or not an Euler-angle triple): the home "
        "pose here has R = I, the platform frame aligned with the base");

  const XMLElement* phys = child(x, link, "physical");
  b.mass = number(x, child(x, phys, "mass"));
  b.com = vec3(x, child(x, phys, "com_location"));
  const XMLElement* in = child(x, phys, "inertia");
  auto I = [&](const char* n) { return number(x, child(x, in, n)); };
  // CASPR's tensor is [Ixx Ixy Ixz; Ixy Iyy Iyz; Ixz Iyz Izz] (BodyModelRigid.LoadXmlObj): the
  // products enter with their sign as written, the same matrix this format takes.
  Mat3 M;
  M << I("Ixx"), I("Ixy"), I("Ixz"), I("Ixy"), I("Iyy"), I("Iyz"), I("Ixz"), I("Iyz"), I("Izz");
  const std::string ref = in->Attribute("ref") ? in->Attribute("ref") : "";
  if (ref == "com") {
    b.inertia_com = M;
  } else if (ref == "joint") {
    // About the joint (the link frame origin): moved to the centre of mass as CASPR does.
    b.inertia_com =
        M - b.mass * (b.com.squaredNorm() * Mat3::Identity() - b.com * b.com.transpose());
    b.notes.push_back(
        "inertia: CASPR gives it about the joint (ref=\"joint\"); moved to the centre of mass by "
        "the parallel-axis theorem");
  } else {
    malformed(x, in, "<inertia ref=\"" + ref + "\">: expected ref \"com\" or \"joint\"");
  }
  return b;
}

struct Cable {
  std::string name;
  Vec3 a, b;
  double t_min = kDefaultForceMin_N, t_max = kDefaultForceMax_N;
  std::optional<double> pulley_radius;  // a <base_rotating_pulley>
  Vec3 pulley_axis = Vec3::UnitZ();
};

}  // namespace

std::string robot_file_text(const Json& j) {
  // A newline never occurs inside a dumped string (it is escaped), so only arrays match.
  static const std::regex three(
      R"(\[\n\s*([^\s,\[\]{}"]+),\n\s*([^\s,\[\]{}"]+),\n\s*([^\s,\[\]{}"]+)\n\s*\])");
  return std::regex_replace(j.dump(2), three, "[$1, $2, $3]") + "\n";
}

Json import_caspr_model(const std::string& model_dir, const CasprImportOptions& opt) {
  const fs::path dir(model_dir);
  if (!fs::is_directory(dir)) throw std::runtime_error(model_dir + ": not a folder");
  Xml bx, cx;
  const fs::path bodies_path = find_one(dir, "_bodies.xml");
  const fs::path cables_path = find_one(dir, "_cables.xml");
  load(bx, bodies_path);
  load(cx, cables_path);
  Body body = read_bodies(bx);
  std::vector<std::string> notes = std::move(body.notes);

  const XMLElement* root = cx.doc.RootElement();
  if (!root || std::string(root->Name()) != "cables")
    malformed(cx, root, "expected the root element <cables>");
  const std::string set_id = !opt.cable_set.empty() ? opt.cable_set
                             : root->Attribute("default_cable_set")
                                 ? root->Attribute("default_cable_set")
                                 : "";
  const XMLElement* set = nullptr;
  std::vector<std::string> other_sets;
  for (const XMLElement* s = root->FirstChildElement("cable_set"); s;
       s = s->NextSiblingElement("cable_set")) {
    const std::string id = s->Attribute("id") ? s->Attribute("id") : "";
    if (id == set_id && !set)
      set = s;
    else
      other_sets.push_back(id);
  }
  if (!set)
    throw std::runtime_error(cx.file + ": no <cable_set id=\"" + set_id + "\">" +
                             (opt.cable_set.empty() ? " (its default_cable_set)" : ""));

  std::vector<Cable> cables;
  bool defaulted = false;
  for (const XMLElement* e = set->FirstChildElement(); e; e = e->NextSiblingElement()) {
    Cable c;
    c.name = e->Attribute("name") ? e->Attribute("name") : "#" + std::to_string(cables.size() + 1);
    const std::string kind = e->Name();
    if (kind != "cable_ideal")
      throw CasprRefusal("cable \"" + c.name + "\" is a <" + kind +
                         ">: only ideal (rigid, massless) cables <cable_ideal> map to the format");
    const std::string ref =
        e->Attribute("attachment_reference") ? e->Attribute("attachment_reference") : "";
    if (ref != "joint" && ref != "com")
      malformed(cx, e,
                "cable \"" + c.name + "\": attachment_reference \"" + ref +
                    "\": expected \"joint\" or \"com\"");
    if (const XMLElement* p = e->FirstChildElement("properties")) {
      const XMLElement* lo = p->FirstChildElement("force_min");
      const XMLElement* hi = p->FirstChildElement("force_max");
      if (lo) c.t_min = number(cx, lo);
      if (hi) c.t_max = number(cx, hi);
      defaulted = defaulted || !lo || !hi;
    } else {
      defaulted = true;
    }
    bool have_a = false, have_b = false;
    int points = 0;
    std::vector<std::string> links;  // of each attachment, for the refusal
    for (const XMLElement* at = child(cx, e, "attachments")->FirstChildElement(); at;
         at = at->NextSiblingElement()) {
      const std::string an = at->Name();
      if (an == "base_rotating_pulley" && !have_a) {
        // CASPR's swivelling base pulley (BaseRotatingPulleyAttachment): the cable arrives at
        // fixed_location along cable_entry_vector and wraps over the pulley towards the
        // platform, the construction of the format's pulley (docs/MODEL.md §Pulleys) with
        // a_i = fixed_location and axis = cable_entry_vector.
        ++points;
        links.push_back("0 (a pulley)");
        c.a = vec3(cx, child(cx, at, "fixed_location")) - body.home;
        c.pulley_radius = number(cx, child(cx, at, "pulley_radius"));
        c.pulley_axis = vec3(cx, child(cx, at, "cable_entry_vector"));
        have_a = true;
        continue;
      }
      if (an != "attachment")
        throw CasprRefusal("cable \"" + c.name + "\" has a <" + an +
                           "> (a CASPR winch or pulley model the format has no equivalent of: "
                           "its only pulley is a swivelling guide pulley at a fixed point)");
      ++points;
      const double link = number(cx, child(cx, at, "link"));
      links.push_back(g(link));
      const Vec3 loc = vec3(cx, child(cx, at, "location"));
      if (link == 0.0 && !have_a) {
        c.a = loc - body.home;  // base attachments are in the world frame for either reference
        have_a = true;
      } else if (link == 1.0 && !have_b) {
        // In the link frame: a "com" reference is relative to the centre of mass.
        c.b = ref == "com" ? Vec3(body.com + loc) : loc;
        have_b = true;
      }
    }
    if (points != 2 || !have_a || !have_b) {
      std::string on;
      for (std::size_t k = 0; k < links.size(); ++k)
        on += (k == 0 ? "" : k + 1 == links.size() ? " and " : ", ") + links[k];
      throw CasprRefusal("cable \"" + c.name + "\" has " + std::to_string(points) + " attachments" +
                         (on.empty() ? "" : ", on links " + on) +
                         ": the format needs exactly one on the base (link 0) and one on the "
                         "platform (link 1)");
    }
    cables.push_back(c);
  }
  const int m = static_cast<int>(cables.size());
  if (m < 7 || m > kMaxCables)
    throw CasprRefusal(std::to_string(m) + " cables in cable set \"" + set_id +
                       "\": the format takes 7 to " + std::to_string(kMaxCables) +
                       " (a 6-degree-of-freedom platform needs at least 7 for positive tensions)");

  Json j;
  j["name"] =
      !opt.name.empty() ? opt.name : fs::absolute(dir).lexically_normal().filename().string();
  if (j["name"].get<std::string>().empty())
    j["name"] = fs::absolute(dir).lexically_normal().parent_path().filename().string();
  std::string source = "CASPR model " + bodies_path.filename().string() + " and " +
                       cables_path.filename().string() + ", cable set \"" + set_id +
                       "\" (imported by cdpr robot import --from caspr)";
  if (!opt.origin.empty()) source += "; " + opt.origin;
  j["source"] = source;

  // Robot-wide tension bounds: the first cable's; a cable with other bounds carries its own.
  const double t_lo = cables[0].t_min, t_hi = cables[0].t_max;
  if (defaulted)
    notes.push_back("tension: CASPR gives no force_min/force_max for some cables; those take " +
                    g(kDefaultForceMin_N) + " to " + g(kDefaultForceMax_N) + " N (an assumption)");
  else
    notes.push_back("tension limits: CASPR's force_min and force_max of each cable");

  Vec3 half = Vec3::Zero();
  double plat = 0.0;
  for (const Cable& c : cables) {
    half = half.cwiseMax(c.a.cwiseAbs());
    plat = std::max(plat, c.b.cwiseAbs().maxCoeff());
  }
  std::string frame_note =
      "frame half sizes: the frame anchors' bounding box about the home point (CASPR gives no "
      "frame size)";
  for (int k = 0; k < 3; ++k)
    if (!(half[k] > 1e-9)) {
      half[k] = std::max(0.1 * half.maxCoeff(), 1e-3);
      frame_note += "; the anchors span no width along axis " + std::to_string(k) +
                    ", so that half size is " + g(half[k]) + " m (a placeholder)";
    }
  notes.push_back(frame_note);
  if (plat > 1e-9) {
    notes.push_back(
        "platform half size: the largest platform-anchor coordinate (CASPR gives no platform "
        "size)");
  } else {
    plat = 0.01;
    notes.push_back(
        "platform half size: 0.01 m, a placeholder (every platform anchor is at the "
        "origin and CASPR gives no platform size)");
  }
  notes.push_back(
      "cables: CASPR's ideal cables are massless and of no stated diameter: "
      "cable_density_kg_per_m 0 and the format's default diameter (a placeholder)");
  if (std::any_of(cables.begin(), cables.end(), [](const Cable& c) { return c.pulley_radius; }))
    notes.push_back(
        "pulleys: CASPR's <base_rotating_pulley> (fixed_location, pulley_radius, "
        "cable_entry_vector) as the format's guide pulley (frame anchor, radius_m, axis); CASPR "
        "takes the wrapped arc as an acos, at most half a turn, the format up to a full turn: "
        "the lengths agree while the wrap is under half a turn");
  if (body.joint != "SPATIAL_EULER_XYZ")
    notes.push_back("joint " + body.joint + ": only its translation part of q_initial is used");
  if (!other_sets.empty()) {
    std::string s;
    for (const auto& id : other_sets) s += (s.empty() ? "" : ", ") + std::string("\"") + id + "\"";
    notes.push_back(
        "other cable sets of the model, not in this file (--cable-set ID imports one): " + s);
  }

  // Text from the XML and the command line goes into JSON, which must be UTF-8.
  for (const std::string& text : {j["name"].get<std::string>(), source})
    if (!is_valid_utf8(text))
      throw std::runtime_error(model_dir + ": the robot's name or a cable set id is not UTF-8");
  for (const std::string& note : notes)
    if (!is_valid_utf8(note)) throw std::runtime_error(cx.file + ": a cable set id is not UTF-8");
  j["notes"] = notes;
  j["frame"] = {{"half_length_m", r15(half.x())},
                {"half_width_m", r15(half.y())},
                {"half_height_m", r15(half.z())}};
  Json inertia = Json::array();
  for (int r = 0; r < 3; ++r) inertia.push_back(v3(body.inertia_com.row(r).transpose()));
  j["platform"] = {{"half_size_m", r15(plat)},
                   {"mass_kg", body.mass},
                   {"inertia_kg_m2", inertia},
                   {"com_m", v3(body.com)}};
  j["cable_density_kg_per_m"] = 0.0;
  j["tension_N"] = {{"min", t_lo}, {"max", t_hi}};
  j["gravity_m_s2"] = v3(Vec3(0.0, 0.0, -kGravity_m_s2));
  j["cables"] = Json::array();
  for (const Cable& c : cables) {
    Json cj = {{"frame_anchor_m", v3(c.a)}, {"platform_anchor_m", v3(c.b)}};
    Json t = Json::object();
    if (c.t_min != t_lo) t["min"] = c.t_min;
    if (c.t_max != t_hi) t["max"] = c.t_max;
    if (!t.empty()) cj["tension_N"] = t;
    if (c.pulley_radius)
      cj["pulley"] = {{"radius_m", *c.pulley_radius}, {"axis", v3(c.pulley_axis)}};
    j["cables"].push_back(cj);
  }

  try {
    (void)robot_from_json(nlohmann::json::parse(j.dump()), "imported robot");
  } catch (const std::exception& e) {
    throw CasprRefusal(std::string("the robot format refuses the converted model: ") + e.what());
  }
  return j;
}

}  // namespace cdpr::cli
