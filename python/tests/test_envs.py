"""The Python face of the lab as a researcher uses it: every env passes Gymnasium's
check_env, a Python rollout equals `sparring-lab rollout` bit for bit, the vector env
equals single envs, policy files load and act as the lab's, and bad arguments raise
clear Python exceptions."""
import csv
import importlib.util
import os
import subprocess

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sparring

LAB = os.environ.get("SPARRING_LAB")
DATA = os.environ.get("SPARRING_TEST_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data"))
CYCLE = os.path.join(DATA, "mech-cycle.json")
IMITATE = {"character": "mech", "reference": CYCLE}


def make(env_id, **kwargs):
    if env_id == "Sparring/Imitate-v0":
        kwargs = {**IMITATE, **kwargs}
    return gymnasium.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id", sorted(sparring.ENV_IDS))
def test_every_env_passes_check_env(env_id):
    env = make(env_id)
    check_env(env.unwrapped)  # with its defaults, as a user runs it
    drawn = env.unwrapped._env.has_world  # the modes it lists are the ones it draws
    assert env.unwrapped.metadata["render_modes"] == (["rgb_array"] if drawn else [])
    assert env.unwrapped.dt == env.unwrapped.step_seconds
    if drawn:
        assert env.unwrapped.dt > 0
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    assert obs.dtype == np.float64 and info == {}


def test_ids_cover_the_lab_envs():
    assert {"Sparring/Pendulum-v0", "Sparring/Hopper-v0", "Sparring/Walker2d-v0", "Sparring/HalfCheetah-v0",
            "Sparring/Humanoid-v0", "Sparring/Imitate-v0"} <= set(sparring.ENV_IDS)


def test_terminated_is_a_fall_and_truncated_the_time_limit():
    env = make("Sparring/Hopper-v0")
    env.reset(seed=1)
    for _ in range(2000):  # full-range random actions topple the hopper well within its limit
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    assert terminated and not truncated
    env = make("Sparring/Hopper-v0", max_steps=7)
    env.reset(seed=1)
    ends = [env.step(np.zeros(3))[2:4] for _ in range(7)]
    assert ends[-1] == (False, True) and all(e == (False, False) for e in ends[:-1])


def test_seeds_give_the_same_episode_and_unseeded_resets_continue():
    env = make("Sparring/Walker2d-v0")
    a, _ = env.reset(seed=11)
    b, _ = env.reset(seed=11)
    c, _ = env.reset()
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    other = make("Sparring/Walker2d-v0")
    other.reset(seed=11)
    d, _ = other.reset()
    assert np.array_equal(c, d), "the first unseeded episode after seed 11 is the same in every env"


def lab_rollout(tmp_path, env, seed, actions, *extra):
    actions_csv = tmp_path / "actions.csv"
    with open(actions_csv, "w") as f:
        for a in actions:
            f.write(",".join(repr(float(x)) for x in a) + "\n")
    out = tmp_path / "rollout.csv"
    subprocess.run([LAB, "rollout", "--env", env, "--actions", str(actions_csv), "--seed", str(seed), "--out", str(out),
                    *extra], check=True, capture_output=True, text=True, timeout=120)
    with open(out) as f:
        return list(csv.DictReader(f))


@pytest.mark.skipif(not LAB, reason="SPARRING_LAB (the sparring-lab binary) is not set")
@pytest.mark.parametrize("name", ["hopper", "pendulum", "humanoid", "boxer-reach"])
def test_a_python_rollout_equals_the_lab_rollout_bit_for_bit(tmp_path, name):
    rng = np.random.default_rng(5)
    env = sparring.SparringEnv(name)
    actions = rng.uniform(env.action_space.low, env.action_space.high, (40, env.action_space.shape[0]))
    rows = lab_rollout(tmp_path, name, 17, actions)
    obs, _ = env.reset(seed=17)
    for t, row in enumerate(rows):
        before = obs
        obs, reward, terminated, truncated, _ = env.step(actions[t])
        assert [float(row[f"obs_{i}"]) for i in range(len(before))] == before.tolist(), f"step {t}"
        assert float(row["reward"]) == reward, f"step {t}"
        assert (row["terminated"], row["truncated"]) == (str(int(terminated)), str(int(truncated)))
        state = env.unwrapped.state()
        assert all(float(row[k]) == v for k, v in state.items()), f"step {t}: state differs"
        if terminated or truncated:
            break
    assert len(rows) == t + 1


def test_the_vector_env_equals_single_envs_across_autoresets():
    n, steps = 3, 60
    vec = gymnasium.make_vec("Sparring/Hopper-v0", num_envs=n, vectorization_mode="vector_entry_point", threads=2)
    assert isinstance(vec.unwrapped, sparring.SparringVectorEnv)
    assert vec.observation_space.shape == (n, vec.single_observation_space.shape[0])
    singles = [sparring.SparringEnv("hopper") for _ in range(n)]
    obs, _ = vec.reset(seed=40)
    expected = [s.reset(seed=40 + i)[0] for i, s in enumerate(singles)]
    assert np.array_equal(obs, np.stack(expected))
    rng = np.random.default_rng(2)
    ended = [False] * n
    resets = 0
    for _ in range(steps):
        actions = rng.uniform(-1, 1, (n, vec.single_action_space.shape[0]))
        obs, rewards, terminated, truncated, _ = vec.step(actions)
        for i, s in enumerate(singles):
            if ended[i]:  # next-step autoreset: this step reset the slot
                want, r, te, tr = s.reset()[0], 0.0, False, False
                resets += 1
            else:
                want, r, te, tr, _ = s.step(actions[i])
            assert np.array_equal(obs[i], want) and rewards[i] == r and (terminated[i], truncated[i]) == (te, tr)
            ended[i] = te or tr
    assert resets > 0, "no episode ended: the autoreset was not exercised"


@pytest.mark.skipif(not LAB, reason="SPARRING_LAB (the sparring-lab binary) is not set")
def test_a_lab_policy_file_loads_and_acts_as_the_lab_rollout(tmp_path):
    run = tmp_path / "run"
    subprocess.run([LAB, "train", "--env", "pendulum", "--steps", "400", "--iteration-steps", "200", "--out", str(run)],
                   check=True, capture_output=True, text=True, timeout=300)
    policy = sparring.load_policy(run / "policy.json")
    assert policy.env_name == "pendulum"
    out = tmp_path / "episode.csv"
    subprocess.run([LAB, "rollout", "--policy", str(run / "policy.json"), "--seed", "9", "--out", str(out)],
                   check=True, capture_output=True, text=True, timeout=120)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    env = policy.make_env()
    obs, _ = env.reset(seed=9)
    for t, row in enumerate(rows):
        action = policy(obs)
        assert [float(row[f"action_{i}"]) for i in range(len(action))] == action.tolist(), f"step {t}"
        obs, reward, terminated, truncated, _ = env.step(action)
        assert float(row["reward"]) == reward
    assert terminated or truncated
    batch = policy(np.stack([obs, obs]))
    assert batch.shape == (2, 1) and np.array_equal(batch[0], policy(obs))


def test_bad_arguments_raise_clear_exceptions(tmp_path):
    with pytest.raises(ValueError, match="unknown environment 'hoper'"):
        sparring.SparringEnv("hoper")
    with pytest.raises(ValueError, match="unknown env option 'speed'"):
        sparring.SparringEnv("hopper", speed=3)
    with pytest.raises(TypeError, match="'max_steps' must be int, not str"):
        sparring.SparringEnv("hopper", max_steps="many")
    with pytest.raises(ValueError, match="needs a reference"):
        sparring.SparringEnv("imitate", character="mech")
    with pytest.raises(ValueError, match="missing.json"):
        sparring.SparringEnv("imitate", character="mech", reference=str(tmp_path / "missing.json"))
    with pytest.raises(ValueError, match="render_mode"):
        sparring.SparringEnv("hopper", render_mode="human")
    env = sparring.SparringEnv("hopper")
    with pytest.raises(RuntimeError, match="before reset"):
        env.step(np.zeros(3))
    env.reset(seed=1)
    with pytest.raises(ValueError, match=r"action of shape \(2,\), the env takes \(3,\)"):
        env.step(np.zeros(2))
    with pytest.raises(ValueError):
        env.step("left")
    obs, *_ = env.step(np.full(3, np.nan))  # a non-finite action is the env's to clip, not a crash
    assert np.isfinite(obs).all()
    with pytest.raises(ValueError, match="num_envs"):
        sparring.SparringVectorEnv("hopper", num_envs=0)
    vec = sparring.SparringVectorEnv("hopper", num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions of shape \(3,\)"):
        vec.step(np.zeros(3))
    with pytest.raises(ValueError, match="policy.json"):
        sparring.load_policy(tmp_path / "policy.json")


HAVE_RENDER = importlib.util.find_spec("sparring._render") is not None
EXPECT_RENDER = os.environ.get("SPARRING_EXPECT_RENDER") == "1"  # the build made it: a skip would hide a break


def test_the_render_module_is_there_when_the_build_made_it():
    assert HAVE_RENDER or not EXPECT_RENDER, "the build made sparring._render but it does not import"


@pytest.mark.skipif(not HAVE_RENDER, reason="sparring._render was not built (no EGL)")
@pytest.mark.parametrize("env_id", ["Sparring/Hopper-v0", "Sparring/Humanoid-v0", "Sparring/Imitate-v0",
                                    "Sparring/BoxerReach-v0"])
def test_rgb_array_renders_the_world_offscreen(env_id):
    env = make(env_id, render_mode="rgb_array", render_width=160, render_height=120)
    check_env(env.unwrapped)  # with its render check
    env.reset(seed=2)
    first = env.render()
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    # The character is drawn over the background: the image is not one colour.
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 20
    for _ in range(15):
        *_, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    assert (env.render() != first).any(), "the image did not follow the world"
    assert env.unwrapped.metadata["render_fps"] > 0


def test_render_mode_errors_are_clear():
    with pytest.raises(ValueError, match="'rgb_array' only"):
        sparring.SparringEnv("hopper", render_mode="human")
    with pytest.raises(ValueError, match="'pendulum' has no physical world"):
        sparring.SparringEnv("pendulum", render_mode="rgb_array")
    assert sparring.SparringEnv("hopper").render() is None  # no render_mode: nothing drawn


def test_action_repeat_holds_actions_at_the_llc_rate():
    env = sparring.SparringEnv("walker2d", action_repeat=12)  # the LLC paper's 10 Hz
    assert abs(env.step_seconds - 0.096) < 1e-12 and env.spec_max_steps == 1000 // 12
    with pytest.raises(ValueError, match="action repeat is for the ODE locomotion envs"):
        sparring.SparringEnv("pendulum", action_repeat=2)


@pytest.mark.skipif(not LAB, reason="SPARRING_LAB (the sparring-lab binary) is not set")
def test_an_llc_wrapped_env_takes_target_states_as_actions(tmp_path):
    data, run = tmp_path / "hopper.bin", tmp_path / "llc"
    subprocess.run([LAB, "explore", "--env", "hopper", "--states", "500", "--out", str(data)], check=True, capture_output=True)
    subprocess.run([LAB, "llc", "--data", str(data), "--horizon", "2", "--steps", "50", "--eval-every", "50", "--eval-pairs", "5", "--rl-iterations", "0",
                    "--out", str(run)], check=True, capture_output=True)
    env = gymnasium.make("Sparring/Hopper-v0", llc=str(run / "llc.json"), task="walk")
    check_env(env.unwrapped)
    assert env.action_space.shape == (2 * 11,) and env.unwrapped.step_seconds == pytest.approx(0.096)
    with pytest.raises(ValueError, match="is an LLC of 'hopper', not of 'walker2d'"):
        sparring.SparringEnv("walker2d", llc=str(run / "llc.json"))
