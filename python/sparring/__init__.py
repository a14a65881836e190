"""The sparring lab's environments for Python: Gymnasium envs over the C++ envs.

    import gymnasium, sparring
    env = gymnasium.make("Sparring/Hopper-v0")
    envs = gymnasium.make_vec("Sparring/Hopper-v0", num_envs=16, vectorization_mode="vector_entry_point")
    policy = sparring.load_policy("runs/hopper/policy.json")

Importing the package registers every env under ``Sparring/<Name>-v0``. Options of the
lab's envs (``task``, ``actions``, ``character``, ``reference``, ``termination``, ...)
are keyword arguments of ``gymnasium.make``. Steps, seeds and rewards are the C++
env's own, bit for bit the same as ``sparring-lab rollout``.
"""
import os

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space

try:
    from . import _sparring as _native
except ImportError as error:  # pragma: no cover - a broken install says what is missing
    raise ImportError(f"sparring's native module is missing or does not load ({error}); "
                      "build it with ./dev.sh build or install with pip install .") from error

__all__ = ["SparringEnv", "SparringVectorEnv", "Policy", "load_policy", "ENV_IDS", "assets_dir"]

# Gymnasium ids for the lab's env names.
_IDS = {"pendulum": "Pendulum", "quadratic2d": "Quadratic2d", "hopper": "Hopper", "walker2d": "Walker2d",
        "halfcheetah": "HalfCheetah", "humanoid": "Humanoid", "imitate": "Imitate", "boxer-reach": "BoxerReach"}
ENV_IDS = {f"Sparring/{_IDS.get(name, name.capitalize())}-v0": name for name in _native.env_names()}


def assets_dir():
    """The assets an installed package carries, else SPARRING_ASSETS or the build's folder."""
    bundled = os.path.join(os.path.dirname(os.path.abspath(__file__)), "assets")
    if os.path.isdir(bundled) and not os.environ.get("SPARRING_ASSETS"):
        return bundled
    return _native.default_assets()


def _first_seed(np_random):
    return int(np_random.integers(0, 2**63))


class SparringEnv(gymnasium.Env):
    """One lab env. ``reset(seed=s)`` starts the episode the lab starts with seed s;
    a reset without a seed continues from the last seeded one (the k-th such episode
    gets the lab's ``mix_seed(s, k)``)."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, env_name, render_mode=None, assets=None, render_width=480, render_height=360, **options):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: the envs render 'rgb_array' only "
                             "(sparring --view policy.json shows a policy in a window)")
        self.env_name = env_name
        self._env = _native.Env(env_name, assets or assets_dir(), dict(options))
        if render_mode is not None and not self._env.has_world:
            raise ValueError(f"render_mode {render_mode!r}: env {env_name!r} has no physical world to draw")
        self.render_mode = render_mode
        self._render_size = (int(render_width), int(render_height))
        self._view = None
        # Only the modes this env draws: an env without a world (pendulum) draws none.
        self.metadata = dict(self.metadata, render_modes=["rgb_array"] if self._env.has_world else [])
        if self._env.step_seconds > 0:
            self.metadata["render_fps"] = round(1.0 / self._env.step_seconds)
        self.observation_space = spaces.Box(-np.inf, np.inf, (self._env.observations,), np.float64)
        self.action_space = spaces.Box(self._env.low, self._env.high, dtype=np.float64)
        self.spec_max_steps = self._env.max_steps
        self.step_seconds = self._env.step_seconds
        self._seeded = False

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"reset options {sorted(options)}: the lab's envs take none (pass env options to make)")
        if seed is None and not self._seeded:
            seed = _first_seed(self.np_random)
        obs = self._env.reset(seed)
        self._seeded = True
        return obs, {}

    def step(self, action):
        obs, reward, terminated, truncated = self._env.step(np.asarray(action, dtype=np.float64))
        return obs, reward, terminated, truncated, {}

    def render(self):
        """With render_mode="rgb_array": the world now, a (height, width, 3) uint8 array
        drawn offscreen (EGL) from the side-following camera of ``sparring --view``."""
        if self.render_mode is None:
            return None
        if self._view is None:
            try:
                from . import _render
            except ImportError as e:
                raise RuntimeError("render_mode='rgb_array' needs sparring._render, which is built where EGL is "
                                   "present (apt-get install libegl-dev libegl-mesa0, then rebuild)") from e
            self._view = _render.View(*self._render_size)
        return self._view.render(self._env.world())

    @property
    def dt(self):
        """Simulated seconds per step (as Gymnasium's MuJoCo envs have it)."""
        return self._env.step_seconds

    def state(self):
        """The physical state, as the named columns of a lab rollout CSV."""
        return dict(zip(self._env.state_names(), self._env.state()))


class SparringVectorEnv(gymnasium.vector.VectorEnv):
    """N copies of a lab env stepped together in C++ (worker threads, no Python per env),
    with Gymnasium's next-step autoreset. Slot i of ``reset(seed=s)`` is the single
    env's ``reset(seed=s + i)``, and stays so across autoresets."""

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(self, env_name, num_envs=1, threads=None, assets=None, render_mode=None, **options):
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r}: the vector env does not render; "
                             "make a single env with render_mode='rgb_array'")
        threads = threads or min(num_envs, os.cpu_count() or 1)
        self.env_name = env_name
        self._envs = _native.BatchEnv(env_name, assets or assets_dir(), dict(options), num_envs, threads)
        self.num_envs = num_envs
        self.single_observation_space = spaces.Box(-np.inf, np.inf, (self._envs.observations,), np.float64)
        self.single_action_space = spaces.Box(self._envs.low, self._envs.high, dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._np_random = None

    def reset(self, *, seed=None, options=None):
        if options:
            raise ValueError(f"reset options {sorted(options)}: the lab's envs take none")
        if seed is None:
            seeds = [_first_seed(self.np_random) for _ in range(self.num_envs)]
        elif isinstance(seed, int):
            self._np_random, _ = gymnasium.utils.seeding.np_random(seed)
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = [int(s) for s in seed]
        return self._envs.reset(seeds), {}

    def step(self, actions):
        obs, rewards, terminated, truncated = self._envs.step(np.asarray(actions, dtype=np.float64))
        return obs, rewards, terminated, truncated, {}


class Policy:
    """A lab policy file (``sparring-lab train`` writes DIR/policy.json): its env, and its
    deterministic (mean) action for one observation or a batch of them."""

    def __init__(self, path):
        self._policy = _native.Policy(os.fspath(path))
        self.env_name = self._policy.env
        self.env_options = dict(self._policy.env_options)

    def make_env(self, **options):
        """The env the policy was trained on, with the character and reference it used."""
        return SparringEnv(self.env_name, **{**self.env_options, **options})

    def __call__(self, observation):
        return self._policy.act(np.asarray(observation, dtype=np.float64))


def load_policy(path):
    return Policy(path)


def _register():
    for env_id, name in ENV_IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point=SparringEnv, vector_entry_point=SparringVectorEnv,
                           kwargs={"env_name": name})


_register()
