#include "controllers/learning/policy_file.h"
#include "controllers/learning/policy_json.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/json_fields.h"

namespace sparring {

using nlohmann::json;

json vectorJson(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

Eigen::VectorXd readVector(const JsonField& f, long size) {
  const std::vector<double> v = f.numbers();
  if (size >= 0 && static_cast<long>(v.size()) != size)
    f.fail("expected " + std::to_string(size) + " numbers, found " + std::to_string(v.size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
}

json adamJson(Adam& a) {
  return {{"steps", a.steps()}, {"m", vectorJson(a.firstMoment())}, {"v", vectorJson(a.secondMoment())}};
}

void readAdam(const JsonField& f, Adam& a) {
  f.allowOnlyKeys({"steps", "m", "v"});
  const long n = a.firstMoment().size();
  a.steps() = f["steps"].integer();
  a.firstMoment() = readVector(f["m"], n);
  a.secondMoment() = readVector(f["v"], n);
}

namespace {

json mlpJson(const Mlp& m) {
  return {{"widths", m.widths()},
          {"hidden_activation", activationName(m.hiddenActivation())},
          {"output_activation", activationName(m.outputActivation())},
          {"parameters", vectorJson(m.parameters())}};
}

Mlp readMlp(const JsonField& f) {
  f.allowOnlyKeys({"widths", "hidden_activation", "output_activation", "parameters"});
  std::vector<int> widths;
  for (const auto& w : f["widths"].elements(2)) {
    const int v = w.integer();
    if (v < 1 || v > 100000) w.fail("a layer width must be between 1 and 100000");
    widths.push_back(v);
  }
  Activation hidden, output;
  if (!parseActivation(f["hidden_activation"].string(), hidden)) f["hidden_activation"].fail("unknown activation");
  if (!parseActivation(f["output_activation"].string(), output)) f["output_activation"].fail("unknown activation");
  Mlp m(widths, hidden, output);
  m.parameters() = readVector(f["parameters"], m.parameterCount());
  return m;
}

json normalizerJson(const RunningNormalizer& n) {
  return {{"mean", vectorJson(n.mean())}, {"variance", vectorJson(n.variance())}, {"count", n.count()}};
}

void readNormalizer(const JsonField& f, RunningNormalizer& n, int size) {
  f.allowOnlyKeys({"mean", "variance", "count"});
  n = RunningNormalizer(size);
  n.mean() = readVector(f["mean"], size);
  n.variance() = readVector(f["variance"], size);
  if ((n.variance().array() < 0).any()) f["variance"].fail("variances must not be negative");
  n.count() = f["count"].positiveNumber();
}

json policyJson(const std::string& env, const GaussianPolicy& p, const RunningNormalizer* norm, const EnvOptions& envOptions = {}) {
  const PolicyOptions& c = p.config();
  json j = {{"format", "sparring-policy"},
            {"version", 1},
            {"env", env},
            {"observations", p.observations()},
            {"low", vectorJson(p.low())},
            {"high", vectorJson(p.high())},
            {"hidden", c.hidden},
            {"activation", activationName(c.activation)},
            {"std", c.std == StdMode::Free ? "free" : "network"},
            {"soft_clip", c.softClip},
            {"init_std", c.initStd},
            {"mean_net", mlpJson(p.meanNet())}};
  if (c.std == StdMode::Free) j["log_std"] = vectorJson(p.freeLogStd());
  else j["std_net"] = mlpJson(p.stdNet());
  if (norm) j["observation_normalizer"] = normalizerJson(*norm);
  if (!envOptions.character.empty() || !envOptions.reference.empty())
    j["env_options"] = {{"character", envOptions.character}, {"reference", envOptions.reference}};
  if (envOptions.actionRepeat > 1) j["env_options"]["action_repeat"] = envOptions.actionRepeat;
  if (!envOptions.task.empty()) j["env_options"]["task"] = envOptions.task;
  if (!envOptions.llc.empty()) j["env_options"]["llc"] = envOptions.llc;
  // The imitation env's observation and actions (written only where they differ from
  // the released ones, so older readers still read the file).
  if (envOptions.observation != "released") j["env_options"]["observation"] = envOptions.observation;
  if (envOptions.actions != "target") {
    j["env_options"]["actions"] = envOptions.actions;
    j["env_options"]["residual_scale"] = envOptions.residualScale;
  }
  if (!envOptions.taskSpeed.empty()) j["env_options"]["task_speed"] = envOptions.taskSpeed;
  return j;
}

PolicyFile readPolicy(const JsonField& f, std::initializer_list<const char*> extraKeys) {
  std::vector<const char*> keys{"format", "version", "env", "observations", "low", "high", "hidden", "activation",
                                "std", "soft_clip", "init_std", "mean_net", "log_std", "std_net", "observation_normalizer",
                                "env_options"};
  keys.insert(keys.end(), extraKeys.begin(), extraKeys.end());
  for (const auto& item : f.raw().items()) {
    bool known = false;
    for (const char* k : keys) known = known || item.key() == k;
    if (!known) f[item.key().c_str()].fail("unknown field");
  }
  PolicyFile out;
  out.env = f["env"].string();
  if (auto e = f.optional("env_options")) {
    e->allowOnlyKeys({"character", "reference", "action_repeat", "task", "llc", "observation", "actions", "residual_scale", "task_speed"});
    if (e->has("character")) out.envOptions.character = (*e)["character"].string();
    if (e->has("reference")) out.envOptions.reference = (*e)["reference"].string();
    if (e->has("action_repeat")) out.envOptions.actionRepeat = (*e)["action_repeat"].integer();
    if (e->has("task")) out.envOptions.task = (*e)["task"].string();
    if (e->has("llc")) out.envOptions.llc = (*e)["llc"].string();
    if (e->has("observation")) out.envOptions.observation = (*e)["observation"].string();
    if (e->has("actions")) out.envOptions.actions = (*e)["actions"].string();
    if (e->has("residual_scale")) out.envOptions.residualScale = (*e)["residual_scale"].number();
    if (e->has("task_speed")) out.envOptions.taskSpeed = (*e)["task_speed"].string();
  }
  const int obs = f["observations"].integer();
  if (obs < 1 || obs > 100000) f["observations"].fail("must be between 1 and 100000");
  Eigen::VectorXd low = readVector(f["low"], -1), high = readVector(f["high"], static_cast<long>(low.size()));
  if (low.size() < 1 || ((high - low).array() <= 0).any()) f["high"].fail("action bounds need low < high");
  PolicyOptions c;
  c.hidden.clear();
  for (const auto& h : f["hidden"].elements()) c.hidden.push_back(h.integer());
  if (!parseActivation(f["activation"].string(), c.activation)) f["activation"].fail("unknown activation");
  const std::string std = f["std"].string();
  if (std != "free" && std != "network") f["std"].fail("expected \"free\" or \"network\"");
  c.std = std == "free" ? StdMode::Free : StdMode::Network;
  c.softClip = f["soft_clip"].boolean();
  c.initStd = f["init_std"].positiveNumber();
  std::mt19937_64 rng(0);
  out.policy = GaussianPolicy(obs, low, high, c, rng);
  Mlp mean = readMlp(f["mean_net"]);
  if (mean.widths() != out.policy.meanNet().widths()) f["mean_net"]["widths"].fail("does not match the policy's architecture");
  Mlp stdNet;
  Eigen::VectorXd logStd;
  if (c.std == StdMode::Free) {
    logStd = readVector(f["log_std"], low.size());
  } else {
    stdNet = readMlp(f["std_net"]);
    if (stdNet.widths() != out.policy.stdNet().widths()) f["std_net"]["widths"].fail("does not match the policy's architecture");
  }
  out.policy.assign(std::move(mean), std::move(stdNet), std::move(logStd));
  if (auto n = f.optional("observation_normalizer")) {
    out.normalized = true;
    readNormalizer(*n, out.normalizer, obs);
  }
  return out;
}

json readDocument(const std::string& path, json& doc) {
  doc = JsonField::parseDocument(JsonField::readFile(path), path);
  return doc;
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("write error on " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

void savePolicy(const std::string& path, const std::string& env, const GaussianPolicy& policy,
                const RunningNormalizer* normalizer, const EnvOptions& envOptions) {
  writeFileAtomically(path, policyJson(env, policy, normalizer, envOptions).dump() + "\n");
}

nlohmann::json policyToJson(const std::string& env, const GaussianPolicy& policy, const RunningNormalizer* normalizer,
                            const EnvOptions& envOptions) {
  return policyJson(env, policy, normalizer, envOptions);
}

PolicyFile policyFromJson(const JsonField& f) {
  f.requireFormat("sparring-policy");
  return readPolicy(f, {});
}

PolicyFile loadPolicy(const std::string& path) {
  json doc;
  readDocument(path, doc);
  JsonField f(doc, path, "");
  f.requireFormat("sparring-policy");
  return readPolicy(f, {});
}

void saveCheckpoint(const std::string& path, const std::string& env, Trainer& t) {
  json j = policyJson(env, t.policy(), &t.observationNormalizer());
  j["format"] = "sparring-checkpoint";
  j["algorithm"] = algorithmName(t.config().algorithm);
  j["iteration"] = t.iteration();
  j["steps"] = t.steps();
  j["value_net"] = mlpJson(t.value());
  j["return_normalizer"] = normalizerJson(t.returnNormalizer());
  if (t.config().observationScaling == ObservationScaling::Shrinking) {
    const ShrinkingScaler& s = t.observationScaler();
    j["observation_scaler"] = {{"square_mean", vectorJson(s.squareMean())}, {"scale", vectorJson(s.scale())}, {"updates", s.updates()}};
  }
  j["adam"] = {{"mean", adamJson(t.meanAdam())}, {"std", adamJson(t.stdAdam())}, {"value", adamJson(t.valueAdam())}};
  writeFileAtomically(path, j.dump() + "\n");
}

void loadCheckpoint(const std::string& path, const std::string& env, Trainer& t) {
  json doc;
  readDocument(path, doc);
  JsonField f(doc, path, "");
  f.requireFormat("sparring-checkpoint");
  PolicyFile p = readPolicy(f, {"algorithm", "iteration", "steps", "value_net", "return_normalizer", "adam", "observation_scaler"});
  if (p.env != env) f["env"].fail("the checkpoint is for env '" + p.env + "', not '" + env + "'");
  if (f["algorithm"].string() != algorithmName(t.config().algorithm))
    f["algorithm"].fail(std::string("the checkpoint is for ") + f["algorithm"].string() + ", not " + algorithmName(t.config().algorithm));
  const auto& cur = t.policy();
  if (p.policy.meanNet().widths() != cur.meanNet().widths() || p.policy.config().std != cur.config().std ||
      p.policy.config().softClip != cur.config().softClip || p.policy.config().activation != cur.config().activation)
    f["hidden"].fail("the checkpoint's policy architecture differs from this run's settings");
  Mlp value = readMlp(f["value_net"]);
  if (value.widths() != t.value().widths()) f["value_net"]["widths"].fail("does not match this run's value network");
  const long iteration = f["iteration"].integer(), steps = static_cast<long>(f["steps"].number());
  if (iteration < 0 || steps < 0) f["iteration"].fail("counters must not be negative");
  t.policy() = std::move(p.policy);
  t.value() = std::move(value);
  if (p.normalized) t.observationNormalizer() = p.normalizer;
  readNormalizer(f["return_normalizer"], t.returnNormalizer(), 1);
  if (t.config().observationScaling == ObservationScaling::Shrinking) {
    const JsonField s = f["observation_scaler"];
    s.allowOnlyKeys({"square_mean", "scale", "updates"});
    const long size = t.observationScaler().scale().size();
    Eigen::VectorXd squareMean = readVector(s["square_mean"], size), scale = readVector(s["scale"], size);
    if ((squareMean.array() < 0).any()) s["square_mean"].fail("must not be negative");
    if (!(scale.array() > 0).all()) s["scale"].fail("must be positive");
    const long updates = s["updates"].integer();
    if (updates < 0) s["updates"].fail("must not be negative");
    t.observationScaler().restore(std::move(squareMean), std::move(scale), updates);
  }
  f["adam"].allowOnlyKeys({"mean", "std", "value"});
  readAdam(f["adam"]["mean"], t.meanAdam());
  readAdam(f["adam"]["std"], t.stdAdam());
  readAdam(f["adam"]["value"], t.valueAdam());
  t.resumeAt(iteration, steps);
}

}  // namespace sparring
