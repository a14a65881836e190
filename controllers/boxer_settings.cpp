#include "controllers/boxer_settings.h"

#include "controllers/boxer_command.h"

#include <cstdio>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include "engine/json_fields.h"

namespace sparring {

namespace {
constexpr double kDeg = std::numbers::pi / 180;

double fraction(const JsonField& f, const char* key, double fallback) {
  auto v = f.optional(key);
  if (!v) return fallback;
  double x = v->number();
  if (x < 0 || x > 1) v->fail("must be between 0 and 1");
  return x;
}
}  // namespace

CommitmentMode parseCommitmentMode(const std::string& name) {
  for (CommitmentMode m : {CommitmentMode::Off, CommitmentMode::Deviation, CommitmentMode::Margin, CommitmentMode::Freeze})
    if (name == commitmentModeName(m)) return m;
  throw std::invalid_argument("unknown commitment mode '" + name + "' (expected off, deviation, margin or freeze)");
}

const char* commitmentModeName(CommitmentMode m) {
  switch (m) {
    case CommitmentMode::Off: return "off";
    case CommitmentMode::Deviation: return "deviation";
    case CommitmentMode::Margin: return "margin";
    case CommitmentMode::Freeze: return "freeze";
  }
  return "?";
}

std::string describeCommitment(const CommitmentOptions& c) {
  if (!c.on()) return "off";
  char buf[128];
  switch (c.mode) {
    case CommitmentMode::Deviation: std::snprintf(buf, sizeof buf, "deviation %d ticks weight %g", c.ticks, c.weight); break;
    case CommitmentMode::Margin: std::snprintf(buf, sizeof buf, "margin %g", c.margin); break;
    default: std::snprintf(buf, sizeof buf, "freeze %d ticks", c.ticks); break;
  }
  return std::string(buf) + (c.followLink ? " (ticks from the link)" : "") + (c.shapeSearch ? ", shaped search" : "") + (c.reachSeed ? ", reach seed" : "") + (c.punchSearchTicks ? ", punches searched " + std::to_string(c.punchSearchTicks) + " ticks" : "") + ", release " + std::to_string(c.releaseMeters).substr(0, 4) + " m";
}

const char* commandName(CommandType t) {
  switch (t) {
    case CommandType::Ready: return "ready";
    case CommandType::MoveHand: return "move";
    case CommandType::Punch: return "punch";
    case CommandType::Guard: return "guard";
  }
  return "?";
}

ControllerOptions defaultControllerSettings(const CharacterDef& character) {
  ControllerOptions s;
  s.costs.poseDof.assign(character.dofCount(), 1.0);
  return s;
}

DamageRule loadDamageRule(const std::string& path) {
  nlohmann::json json = JsonField::parseDocument(JsonField::readFile(path), path);
  JsonField doc(json, path, "");
  doc.requireFormat("sparring-match-rules");
  DamageRule r;
  auto d = doc["damage"];
  d.allowOnlyKeys({"min_momentum", "head_multiplier", "damage_per_momentum", "hands", "head", "torso"});
  r.minMomentum = d["min_momentum"].positiveNumber();
  auto names = [&](const char* key, std::vector<std::string>& out) {
    if (auto f = d.optional(key)) {
      out.clear();
      for (auto& e : f->elements(1)) out.push_back(e.string());
    }
  };
  names("hands", r.hands);
  names("head", r.head);
  names("torso", r.torso);
  return r;
}

ControllerOptions loadControllerSettings(const std::string& path, const CharacterDef& character) {
  nlohmann::json json = JsonField::parseDocument(JsonField::readFile(path), path);
  JsonField doc(json, path, "");
  doc.requireFormat("sparring-controller");
  // The match rules own the tick rate and the damage rule (see loadContent()).
  for (const char* moved : {"tick_hz", "match_rules"})
    if (doc.optional(moved))
      doc[moved].fail("is no longer a controller setting: the match rules file owns the tick rate (match.tick_hz) "
                      "and the damage rule, so that a match and its planners use one of each");
  doc.allowOnlyKeys({"format", "version", "description", "horizon_s", "optimizer", "population",
                     "sigma_deg", "punch_sigma_deg", "eigen_gap", "seeding", "budget", "opponent_plan_s", "planning_model", "costs",
                     "guard_offset", "hands", "seed", "punch_margin", "punch_radius_m", "keep_distribution", "commitment"});
  ControllerOptions s = defaultControllerSettings(character);
  s.horizon = doc.positiveNumber("horizon_s", s.horizon);
  if (s.horizon < 0.1 || s.horizon > 5) doc["horizon_s"].fail("must be between 0.1 and 5 seconds");
  if (auto o = doc.optional("optimizer")) {
    try {
      s.optimizer = parseOptimizerKind(o->string());
    } catch (const std::invalid_argument& e) {
      o->fail(e.what());
    }
  }
  s.population = doc.integer("population", s.population);
  if (s.population < 4 || s.population > 4096) doc["population"].fail("must be between 4 and 4096");
  s.sigma = doc.positiveNumber("sigma_deg", s.sigma / kDeg) * kDeg;
  s.punchSigma = doc.optional("punch_sigma_deg") ? doc["punch_sigma_deg"].positiveNumber() * kDeg : s.sigma;
  for (const char* key : {"sigma_deg", "punch_sigma_deg"})
    if (doc.optional(key) && doc[key].number() > 90) doc[key].fail("must be at most 90 degrees");
  s.eigenGapMultiplier = doc.positiveNumber("eigen_gap", s.eigenGapMultiplier);
  if (s.eigenGapMultiplier < 1) doc["eigen_gap"].fail("must be at least 1 (the tutorial's schedule)");
  if (auto f = doc.optional("seeding")) {
    f->allowOnlyKeys({"previous_best", "ready", "noise_deg"});
    s.seedPreviousFraction = fraction(*f, "previous_best", s.seedPreviousFraction);
    s.seedReadyFraction = fraction(*f, "ready", s.seedReadyFraction);
    if (s.seedPreviousFraction + s.seedReadyFraction > 1) f->fail("previous_best + ready must not exceed 1");
    s.seedNoise = f->optional("noise_deg") ? (*f)["noise_deg"].nonNegativeNumber() * kDeg : s.seedNoise;
  }
  if (auto f = doc.optional("budget")) {
    f->allowOnlyKeys({"evaluations", "deadline_ms"});
    s.evaluationsPerTick = f->integer("evaluations", s.evaluationsPerTick);
    if (s.evaluationsPerTick < 0) (*f)["evaluations"].fail("must not be negative");
    s.deadlineSeconds = f->optional("deadline_ms") ? (*f)["deadline_ms"].nonNegativeNumber() / 1000 : 0;
    if (s.evaluationsPerTick == 0 && s.deadlineSeconds == 0) f->fail("needs evaluations or deadline_ms");
  }
  s.opponentPlanSeconds = doc.optional("opponent_plan_s") ? doc["opponent_plan_s"].nonNegativeNumber() : s.opponentPlanSeconds;
  if (auto f = doc.optional("planning_model")) {
    f->allowOnlyKeys({"rate_hz", "solver_iterations"});
    s.planning.rateHz = f->positiveNumber("rate_hz", s.planning.rateHz);
    s.planning.solverIterations = f->integer("solver_iterations", s.planning.solverIterations);
    if (s.planning.solverIterations < 1 || s.planning.solverIterations > 500)
      (*f)["solver_iterations"].fail("must be between 1 and 500");
  }
  if (auto f = doc.optional("costs")) {
    f->allowOnlyKeys({"pose", "pose_joint_weights", "move", "guard", "punch_distance", "punch_miss", "effort"});
    auto w = [&](const char* key, double& v) {
      if (auto x = f->optional(key)) v = x->nonNegativeNumber();
    };
    w("pose", s.costs.pose);
    w("move", s.costs.move);
    w("guard", s.costs.guard);
    w("punch_distance", s.costs.punchDistance);
    w("punch_miss", s.costs.punchMiss);
    w("effort", s.costs.effort);
    if (auto pj = f->optional("pose_joint_weights")) {
      pj->requireObject();
      for (const auto& item : pj->raw().items()) {
        JsonField entry(item.value(), pj->file(), pj->path() + "." + item.key());
        const int j = character.jointIndex(item.key());
        if (j < 0) entry.fail("no joint named '" + item.key() + "' in character " + character.name);
        const double weight = entry.nonNegativeNumber();
        const int first = character.firstDofOfJoint(j);
        for (int d = 0; d < dofCountOf(character.joints[j].type); ++d) s.costs.poseDof[first + d] = weight;
      }
    }
  }
  s.keepDistribution = doc.boolean("keep_distribution", s.keepDistribution);
  s.punchMargin = doc.positiveNumber("punch_margin", s.punchMargin);
  if (s.punchMargin < 1 || s.punchMargin > 5) doc["punch_margin"].fail("must be between 1 and 5");
  s.punchRadius = doc.positiveNumber("punch_radius_m", s.punchRadius);
  if (s.punchRadius < 0.02 || s.punchRadius > 0.5) doc["punch_radius_m"].fail("must be between 0.02 and 0.5 m");
  if (auto f = doc.optional("commitment")) {
    f->allowOnlyKeys({"mode", "ticks", "follow_link", "weight", "margin", "release_m", "shape_search", "reach_seed",
                      "punch_search_ticks"});
    CommitmentOptions& c = s.commitment;
    if (auto m = f->optional("mode")) {
      try {
        c.mode = parseCommitmentMode(m->string());
      } catch (const std::invalid_argument& e) {
        m->fail(e.what());
      }
    }
    c.ticks = f->integer("ticks", c.ticks);
    if (c.ticks < 1 || c.ticks > 60) (*f)["ticks"].fail("must be between 1 and 60 ticks");
    c.followLink = f->boolean("follow_link", c.followLink);
    if (auto w = f->optional("weight")) c.weight = w->nonNegativeNumber();
    c.margin = fraction(*f, "margin", c.margin);
    c.releaseMeters = f->positiveNumber("release_m", c.releaseMeters);
    if (c.releaseMeters > 2) (*f)["release_m"].fail("must be at most 2 m");
    c.shapeSearch = f->boolean("shape_search", c.shapeSearch);
    c.reachSeed = f->boolean("reach_seed", c.reachSeed);
    c.punchSearchTicks = f->integer("punch_search_ticks", c.punchSearchTicks);
    if (c.punchSearchTicks < 0 || c.punchSearchTicks > 60) (*f)["punch_search_ticks"].fail("must be between 0 and 60 ticks");
  }
  if (auto g = doc.optional("guard_offset")) s.guardOffset = g->vec3();
  if (auto h = doc.optional("hands")) {
    auto e = h->elements();
    if (e.size() != 2) h->fail("expected [left effector, right effector]");
    s.hands = {e[0].string(), e[1].string()};
    for (size_t i = 0; i < 2; ++i)
      if (character.effectorIndex(s.hands[i]) < 0) e[i].fail("no effector named '" + s.hands[i] + "'");
  }
  if (auto sd = doc.optional("seed")) s.seed = static_cast<uint64_t>(sd->integer());
  return s;
}

ControllerOptions withEvaluationBudget(ControllerOptions s, int evaluations, uint64_t seed) {
  s.evaluationsPerTick = evaluations;
  s.deadlineSeconds = 0;
  s.seed = seed;
  return s;
}

}  // namespace sparring
