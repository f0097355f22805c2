#!/usr/bin/env python3
"""Set the project up from nothing: `.venv/`, pinned dependencies, the colcon build, `ros2`.

Run by `make setup` with the machine's own python3 (standard library only). Every step is
skipped when its inputs have not changed since it last succeeded, so a second run with
nothing changed takes a few seconds. A failing step stops the run with that step's own
error; nothing later runs on a half-made environment.

Steps:
  0. tools     check for cmake, a C/C++ compiler and make
  1. venv      create `.venv/` with the interpreter running this script
  2. deps      `uv pip install -r requirements.lock` (every package pinned; uv's own pin from
               the lock, installed with pip: uv downloads and unpacks in parallel, about ten
               times quicker than pip)
  3. cmake     rewrite the build machine's paths baked into the ROS wheels' CMake exports
  4. build     `colcon build` of ros_ws/src and the node packages, installed into `.venv/`:
               the interfaces and the Python packages in two runs at once
  5. pth       put the symlinked (develop) packages on the venv's sys.path
  6. ros2      install the project's `ros2` command as `.venv/bin/ros2`
  7. check     import rclpy, every message package and every project package
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.metadata
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar
from xml.etree import ElementTree

ROOT = Path(__file__).resolve().parent.parent
VENV = ROOT / '.venv'
STAMPS = VENV / '.soccer-setup'
# Unset for the build and the check, so that they leave the .pyc of what they import behind
# (compiling all of site-packages at install instead takes 25 s here, more than it saves).
WRITE_NO_BYTECODE = 'PYTHONDONTWRITEBYTECODE'
LOCK = ROOT / 'requirements.lock'
REQUIREMENTS_IN = ROOT / 'requirements.in'
WORKSPACE = ROOT / 'ros_ws'
# Where colcon finds the project's packages (soccer_interfaces, tf2_msgs, soccer_bringup,
# soccer_ros2cli and soccer_rosbag2 live in the workspace, the node packages at the root).
PACKAGE_PATHS = [
    WORKSPACE / 'src',
    ROOT / 'sim_node',
    ROOT / 'worldmodel_node',
    ROOT / 'learner_node',
    ROOT / 'robot_bridge',
]
# Files whose change needs a rebuild. Python modules are installed as symlinks
# (`--symlink-install`), so editing them needs none.
BUILD_INPUT_PATTERNS = [
    'package.xml', 'setup.py', 'setup.cfg', 'CMakeLists.txt', 'resource/*',
    'msg/*.msg', 'srv/*.srv', 'launch/*', 'config/*',
]
IMPORT_CHECK = (
    'import rclpy, rclpy.serialization, std_msgs.msg, geometry_msgs.msg, diagnostic_msgs.msg, '
    'rosgraph_msgs.msg, visualization_msgs.msg, nav_msgs.msg, tf2_msgs.msg, '
    'soccer_interfaces.msg, soccer_interfaces.srv, '
    'sim_node, worldmodel_node, learner_node, robot_bridge, soccer_bringup, soccer_ros2cli, '
    'soccer_rosbag2, numpy, pymunk, mcap, yaml'
)
ROS2_SHIM = '''#!{python}
"""The project's `ros2` command (a subset of ros2cli); defers to a real ROS 2 `ros2` if sourced."""
import sys

from soccer_ros2cli.main import main

if __name__ == '__main__':
    sys.exit(main())
'''

T = TypeVar('T')


class StepError(Exception):
    """A set-up step failed; the message says which and why."""


def venv_python() -> Path:
    """Path of the virtual environment's interpreter."""
    return VENV / 'bin' / 'python'


def run(step: str, cmd: list[str], env: dict[str, str] | None = None) -> None:
    """Run one command of a step, streaming its output; raise StepError when it fails."""
    try:
        result = subprocess.run(cmd, cwd=ROOT, env=env)
    except OSError as exc:
        raise StepError(f'{step}: cannot run {cmd[0]}: {exc}') from exc
    if result.returncode != 0:
        raise StepError(f'{step}: `{" ".join(cmd)}` exited with {result.returncode} '
                         '(its own error is printed above)')


def digest(paths: list[Path], extra: str = '') -> str:
    """SHA-256 over the names and contents of files, plus an extra string."""
    h = hashlib.sha256(extra.encode())
    for path in sorted(paths):
        h.update(str(path.relative_to(ROOT)).encode() + b'\0')
        h.update(path.read_bytes() + b'\0')
    return h.hexdigest()


def stamp_matches(name: str, value: str) -> bool:
    """True when step `name` last succeeded with exactly these inputs."""
    stamp = STAMPS / name
    return stamp.is_file() and stamp.read_text() == value


def write_stamp(name: str, value: str) -> None:
    """Record that step `name` succeeded with these inputs (atomically)."""
    STAMPS.mkdir(parents=True, exist_ok=True)
    tmp = STAMPS / f'.{name}.tmp'
    tmp.write_text(value)
    os.replace(tmp, STAMPS / name)


def clear_stamp(name: str) -> None:
    """Forget a step's success, so that it runs again next time."""
    (STAMPS / name).unlink(missing_ok=True)


REQUIRED_TOOLS = {
    'cmake': 'cmake (Debian: apt-get install cmake)',
    'cc': 'a C compiler (Debian: apt-get install gcc)',
    'c++': 'a C++ compiler (Debian: apt-get install g++)',
    'make': 'make (Debian: apt-get install make)',
}


def step_tools() -> None:
    """Check for the machine's own build tools before anything is built with them."""
    missing = [what for tool, what in REQUIRED_TOOLS.items() if shutil.which(tool) is None]
    if missing:
        raise StepError('tools: missing ' + '; '.join(missing))


def step_venv() -> bool:
    """Create `.venv/` unless a working one is there. Returns True when it was created."""
    if venv_python().is_file():
        return False
    if sys.version_info[:2] != (3, 11):
        raise StepError(f'venv: the ROS 2 Jazzy wheels are built for CPython 3.11; this is '
                         f'{sys.version.split()[0]} ({sys.executable})')
    print(f'[setup] venv: creating {VENV.relative_to(ROOT)} with {sys.executable}', flush=True)
    shutil.rmtree(VENV, ignore_errors=True)
    # Without pip when this interpreter has one to lend (ensurepip takes 8 s of the set-up):
    # only uv is installed with pip, and uv installs everything else.
    without_pip = ['--without-pip'] if host_pip() else []
    run('venv', [sys.executable, '-m', 'venv', *without_pip, str(VENV)])
    return True


def host_pip() -> bool:
    """Whether this script's interpreter has a pip that installs elsewhere (22.3's --python)."""
    if importlib.util.find_spec('pip') is None:
        return False
    release = re.match(r'(\d+)\.(\d+)', importlib.metadata.version('pip'))
    return release is not None and (int(release[1]), int(release[2])) >= (22, 3)


def lock_pin(name: str) -> str:
    """The lock's pin of one package (``name==version``)."""
    for line in LOCK.read_text().splitlines():
        if line.split('==')[0].strip().lower() == name:
            return line.strip()
    raise StepError(f'deps: {LOCK.name} pins no {name}; run `make lock`')


def step_deps(force: bool) -> bool:
    """Install the pinned dependencies when the lock changed. Returns True when it ran."""
    key = digest([LOCK])
    if not force and stamp_matches('deps', key):
        return False
    print('[setup] deps: installing requirements.lock', flush=True)
    clear_stamp('deps')
    clear_stamp('build')
    # The venv's own pip when it has one, else this interpreter's, pointed at the venv.
    pip = ([str(venv_python()), '-m', 'pip'] if (VENV / 'bin' / 'pip').exists()
           else [sys.executable, '-m', 'pip', '--python', str(venv_python())])
    run('deps', [*pip, 'install', '--disable-pip-version-check', '--progress-bar', 'off', '-q',
                 lock_pin('uv')])
    run('deps', [str(VENV / 'bin' / 'uv'), 'pip', 'install', '--quiet',
                 '--python', str(venv_python()), '-r', str(LOCK)])
    write_stamp('deps', key)
    return True


def venv_paths() -> tuple[str, str, str]:
    """The venv's Python include directory, site-packages and numpy include directory."""
    code = ('import sysconfig, numpy; '
            "print(sysconfig.get_paths()['include']); "
            "print(sysconfig.get_paths()['purelib']); "
            'print(numpy.get_include())')
    out = subprocess.run([str(venv_python()), '-c', code], capture_output=True, text=True)
    if out.returncode != 0:
        raise StepError(f'cmake: cannot ask the venv for its paths:\n{out.stderr}')
    include, site, numpy_include = out.stdout.split()
    if not (Path(include) / 'Python.h').is_file():
        raise StepError(f'cmake: the Python headers are missing ({include}/Python.h); '
                         'install them (Debian: python3-dev) and run make setup again')
    return include, site, numpy_include


# The wheels were built in a manylinux container whose Python lives in /opt/python/cpXY-cpXY.
_BUILD_MACHINE_NUMPY = re.compile(
    r'/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/_core/include')
_BUILD_MACHINE_INCLUDE = re.compile(r'/opt/python/cp3\d+-cp3\d+/include/python3\.\d+')


def step_cmake() -> int:
    """Point the wheels' CMake exports at this venv's Python and numpy. Returns files changed."""
    include, _site, numpy_include = venv_paths()
    changed = 0
    for path in (VENV / 'share').glob('*/cmake/*.cmake'):
        text = path.read_text()
        if '/opt/python/' not in text:
            continue
        new = _BUILD_MACHINE_NUMPY.sub(numpy_include, text)
        new = _BUILD_MACHINE_INCLUDE.sub(include, new)
        if new != text:
            tmp = path.with_suffix('.cmake.tmp')
            tmp.write_text(new)
            os.replace(tmp, path)
            changed += 1
    if changed:
        print(f'[setup] cmake: rewrote build-machine paths in {changed} CMake export files',
              flush=True)
    return changed


def manifests() -> list[Path]:
    """The package.xml of every package colcon builds (none under build/, install/, log/)."""
    found = []
    for base in PACKAGE_PATHS:
        for manifest in base.rglob('package.xml'):
            if not any(part in {'build', 'install', 'log'}
                       for part in manifest.parent.relative_to(ROOT).parts):
                found.append(manifest)
    return sorted(found)


def build_inputs() -> list[Path]:
    """Every file whose change needs a new colcon build."""
    files: set[Path] = set()
    for manifest in manifests():
        for pattern in BUILD_INPUT_PATTERNS:
            files.update(p for p in manifest.parent.glob(pattern) if p.is_file())
    return sorted(files)


def cmake_packages() -> list[str]:
    """Names of the packages built with CMake (the interfaces); the others are ament_python."""
    names = []
    for manifest in manifests():
        root = ElementTree.parse(manifest).getroot()
        if root.findtext('export/build_type', 'ament_cmake').strip() != 'ament_python':
            names.append(root.findtext('name').strip())
    return sorted(names)


def build_env() -> dict[str, str]:
    """Environment for colcon: the venv first on PATH and as the ament/CMake prefix.

    Bytecode is written (``WRITE_NO_BYTECODE`` unset): uv installs no .pyc, so where that
    variable is set, as on the CI machines, each of the build's ~40 Python processes (colcon,
    the rosidl generators, ``setup.py``) compiled setuptools, colcon and rosidl from source.

    colcon's make arguments are kept, ``-j<cores> -l<cores>``: the set-up times in the README
    were measured with them (``make setup`` hands colcon an empty MAKEFLAGS).
    """
    env = dict(os.environ)
    env['VIRTUAL_ENV'] = str(VENV)
    env['PATH'] = f'{VENV / "bin"}{os.pathsep}{env.get("PATH", "")}'
    env['AMENT_PREFIX_PATH'] = str(VENV)
    env['CMAKE_PREFIX_PATH'] = str(VENV)
    env.pop('PYTHONPATH', None)
    env.pop(WRITE_NO_BYTECODE, None)
    return env


def colcon_build(log_name: str, selection: list[str]) -> list[str]:
    """The colcon build command of some of the packages, logged under ros_ws/log/<log_name>."""
    return [
        str(VENV / 'bin' / 'colcon'), '--log-base', str(WORKSPACE / 'log' / log_name), 'build',
        '--base-paths', *map(str, PACKAGE_PATHS),
        '--build-base', str(WORKSPACE / 'build'),
        '--install-base', str(VENV),
        '--merge-install', '--symlink-install',
        '--event-handlers', 'console_direct-', 'summary+',
        *selection,
        '--cmake-args', f'-DPython3_EXECUTABLE={venv_python()}',
        '-DPython3_FIND_VIRTUALENV=ONLY', '-DBUILD_TESTING=OFF', '-DSOCCER_C_AND_PYTHON_ONLY=ON',
    ]


def step_build(force: bool) -> bool:
    """colcon-build every package into the venv prefix. Returns True when it ran.

    Two colcon runs at once: the CMake packages (the interfaces, most of the time), and the
    ament_python ones without them. A Python package's install (``setup.py develop``) needs
    nothing of the interfaces, but one colcon run would wait for them, since they are its
    packages' run dependencies: 27 s more after the interfaces' 60 s here.
    """
    inputs = build_inputs()
    key = digest([*inputs, LOCK], extra=str(VENV))
    # The symlinked packages point into the build directory: without it, build again.
    if not force and stamp_matches('build', key) and (WORKSPACE / 'build').is_dir():
        return False
    interfaces = cmake_packages()
    print(f'[setup] build: colcon build of {len(PACKAGE_PATHS)} package paths into '
          f'{VENV.relative_to(ROOT)} ({", ".join(interfaces)} beside the Python packages)',
          flush=True)
    clear_stamp('build')
    env = build_env()
    # colcon marks the install base's layout on each run unless the mark is already there: two
    # runs starting into a fresh venv raced, one reading the file the other had just truncated
    # ("created with the layout ''"). Marked first, neither writes it.
    (VENV / '.colcon_install_layout').write_text('merged\n')
    commands = {'interfaces': colcon_build('interfaces', ['--packages-select', *interfaces]),
                'python': colcon_build('python', ['--packages-ignore', *interfaces])}
    try:
        # The Python packages fill the gaps the interfaces' chain of generators leaves: that
        # chain is the build's critical path, so it gets the cores first.
        running = {name: subprocess.Popen(['nice', '-n', '10', *cmd] if name == 'python'
                                          else cmd, cwd=ROOT, env=env)
                   for name, cmd in commands.items()}
    except OSError as exc:
        raise StepError(f'build: cannot run colcon: {exc}') from exc
    failed = [name for name, proc in running.items() if proc.wait() != 0]
    if failed:
        raise StepError('build: ' + '; '.join(
            f'`{" ".join(commands[name])}` exited with {running[name].returncode}'
            for name in failed) + ' (its own error is printed above)')
    write_stamp('build', key)
    return True


def site_packages() -> Path:
    """The venv's site-packages directory."""
    return VENV / 'lib' / f'python{sys.version_info[0]}.{sys.version_info[1]}' / 'site-packages'


def step_pth() -> bool:
    """Make the develop-installed packages importable with nothing sourced.

    colcon's symlink install registers each ament_python package as an egg-link to its build
    directory and leaves putting that on PYTHONPATH to the workspace's setup scripts; a .pth file
    does the same for every interpreter of the venv. Returns True when the file changed.
    """
    site = site_packages()
    paths = sorted({link.read_text().splitlines()[0].strip() for link in site.glob('*.egg-link')})
    text = ''.join(f'{p}\n' for p in paths if Path(p).is_relative_to(WORKSPACE / 'build'))
    target = site / 'soccer_workspace.pth'
    if target.is_file() and target.read_text() == text:
        return False
    tmp = target.with_suffix('.tmp')
    tmp.write_text(text)
    os.replace(tmp, target)
    return True


def step_ros2() -> bool:
    """Install the `ros2` command into the venv. Returns True when it changed."""
    target = VENV / 'bin' / 'ros2'
    text = ROS2_SHIM.format(python=venv_python())
    if target.is_file() and target.read_text() == text:
        return False
    tmp = target.with_suffix('.tmp')
    tmp.write_text(text)
    tmp.chmod(0o755)
    os.replace(tmp, target)
    print(f'[setup] ros2: installed {target.relative_to(ROOT)}', flush=True)
    return True


def step_check() -> None:
    """Import everything a user imports, with nothing sourced."""
    env = {k: v for k, v in os.environ.items()
           if k not in {'AMENT_PREFIX_PATH', 'PYTHONPATH', 'LD_LIBRARY_PATH',
                        '_ROS_WHEELS_BOOTSTRAP_COMPLETE', 'CMAKE_PREFIX_PATH',
                        WRITE_NO_BYTECODE}}
    try:
        result = subprocess.run([str(venv_python()), '-c', IMPORT_CHECK], env=env, cwd='/')
    except OSError as exc:
        raise StepError(f'check: cannot run the venv interpreter: {exc}') from exc
    if result.returncode != 0:
        raise StepError('check: an import failed in the finished environment (see above)')


def lock() -> None:
    """Re-resolve requirements.in into requirements.lock with a throw-away venv."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        python = Path(tmp) / 'bin' / 'python'
        run('lock', [sys.executable, '-m', 'venv', tmp])
        run('lock', [str(python), '-m', 'pip', 'install', '--disable-pip-version-check', '-q',
                     '-r', str(REQUIREMENTS_IN)])
        report = subprocess.run([str(python), '-m', 'pip', 'inspect'],
                                capture_output=True, text=True, check=True).stdout
    # Only what pip installed: the ROS wheels also carry egg-info records of their own
    # packages, which `pip freeze` would list under names no index serves.
    pins = sorted(f"{d['metadata']['name']}=={d['metadata']['version']}"
                  for d in json.loads(report)['installed']
                  if d.get('installer') == 'pip' and d['metadata']['name'] != 'pip')
    header = ("# Generated by 'make lock' from requirements.in: every package pinned. "
              'Do not edit by hand.\n')
    tmp_lock = LOCK.with_suffix('.tmp')
    tmp_lock.write_text(header + '\n'.join(pins) + '\n')
    os.replace(tmp_lock, LOCK)
    print(f'[setup] lock: wrote {len(pins)} pins to {LOCK.name}')


def main(argv: list[str] | None = None) -> int:
    """Run the set-up steps; exit status 0 on success, 1 on the first failing step."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--force', action='store_true',
                        help='run every step even when its inputs did not change')
    parser.add_argument('--lock', action='store_true',
                        help='re-resolve requirements.in into requirements.lock and stop')
    args = parser.parse_args(argv)
    start = time.monotonic()
    seconds: dict[str, float] = {}

    def timed(name: str, step: Callable[[], T]) -> T:
        began = time.monotonic()
        result = step()
        seconds[name] = time.monotonic() - began
        return result

    try:
        if args.lock:
            lock()
            return 0
        timed('tools', step_tools)
        created = timed('venv', step_venv)
        ran_deps = timed('deps', lambda: step_deps(force=args.force or created))
        timed('cmake', step_cmake)
        ran_build = timed('build', lambda: step_build(force=args.force or ran_deps))
        timed('pth', step_pth)
        timed('ros2', step_ros2)
        timed('check', step_check)
    except StepError as exc:
        print(f'[setup] FAILED in step {exc}', file=sys.stderr)
        return 1
    state = 'set up' if (created or ran_deps or ran_build) else 'up to date'
    steps = ', '.join(f'{name} {s:.1f}' for name, s in seconds.items() if s >= 0.05)
    print(f'[setup] {state} in {time.monotonic() - start:.1f} s ({steps}): '
          f'{VENV.relative_to(ROOT)}/bin/ros2, {VENV.relative_to(ROOT)}/bin/python')
    return 0


if __name__ == '__main__':
    sys.exit(main())
