#!/usr/bin/env python3
"""vcan-vm: run a command against a real SocketCAN vcan0 inside a throw-away QEMU VM.

The host kernel may lack CAN (no AF_CAN, no vcan module).  This tool boots Debian's own
kernel under qemu-system-x86_64 with a busybox initramfs, loads can, can-raw, can-dev and
vcan, creates vcan0 (MTU 72, CAN FD capable) and runs the command there.  The command's
stdout and stderr become the runner's, and its exit status becomes the runner's.

See tools/vcan_vm/README.md for usage.  Invoke it through the launcher tools/vcan-vm.
"""

from __future__ import annotations

import contextlib
import fcntl
import gzip
import hashlib
import json
import lzma
import os
import re
import shlex
import shutil
import socket
import stat
import struct
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO_ROOT = HERE.parent.parent
GUEST_INIT = HERE / "guest-init.sh"

# Bump when the layout of the cache or the base initramfs changes.
FORMAT_VERSION = "1"

META_PACKAGE = "linux-image-amd64"
REQUIRED_MODULES = [  # load order matters: vcan needs can-dev on 6.1
    ("can", "kernel/net/can/can.ko"),
    ("can-raw", "kernel/net/can/can-raw.ko"),
    ("can-dev", "kernel/drivers/net/can/dev/can-dev.ko"),
    ("vcan", "kernel/drivers/net/can/vcan.ko"),
]
EXTRA_MODULES = [  # shipped in the image, not loaded; insmod them yourself if needed
    ("can-bcm", "kernel/net/can/can-bcm.ko"),
    ("can-gw", "kernel/net/can/can-gw.ko"),
    ("can-isotp", "kernel/net/can/can-isotp.ko"),
]
CAN_UTILS = ["candump", "cansend", "cangen"]
XZ_MAGIC = b"\xfd7zXZ\x00"
KERNEL_CMDLINE = "console=ttyS0 quiet loglevel=3 panic=-1 8250.nr_uarts=4 cryptomgr.notests"

# Exit statuses of the runner itself (the command's own status is passed through).
EXIT_VM_DIED = 120      # kernel panic, or the VM ended without reporting a status
EXIT_VCAN_SETUP = 121   # modules would not load, or vcan0 missing / not up
EXIT_TIMEOUT = 124      # VM or command still running after --timeout (like timeout(1))
EXIT_RUNNER = 125       # bad usage, missing host tools, kernel fetch failed

MARKER_RE = re.compile(r"@@vcan-vm:([^@\r\n]*)@@")
PANIC_RE = re.compile(r"Kernel panic - not syncing.*")


class RunnerError(Exception):
    def __init__(self, message: str, code: int = EXIT_RUNNER):
        super().__init__(message)
        self.code = code


def log(msg: str) -> None:
    sys.stderr.write(f"vcan-vm: {msg}\n")
    sys.stderr.flush()


# --------------------------------------------------------------------------- helpers

def run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(cmd, check=True, text=True, capture_output=True, **kw)
    except FileNotFoundError as e:
        raise RunnerError(f"{cmd[0]} not found on the host: {e}") from None
    except subprocess.CalledProcessError as e:
        raise RunnerError(
            f"`{shlex.join(cmd)}` failed (exit {e.returncode}):\n{(e.stderr or e.stdout).strip()}"
        ) from None


@contextlib.contextmanager
def locked(lock_path: Path):
    """Exclusive advisory lock; concurrent runners preparing the cache wait here."""
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def is_elf(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            return f.read(4) == b"\x7fELF"
    except OSError:
        return False


def shared_libs(binary: Path) -> list[tuple[str, Path]]:
    """(path inside the guest, host file) for each library ldd lists, interpreter included.

    Empty for static binaries.  The guest path is the one the binary asks for (ldd's
    path), the content is the resolved file, so symlinks need not be reproduced."""
    try:
        out = subprocess.run(["ldd", str(binary)], text=True, capture_output=True).stdout
    except FileNotFoundError:
        raise RunnerError("ldd not found on the host") from None
    libs = []
    for line in out.splitlines():
        line = line.strip()
        m = re.match(r"\S+ => (/\S+) \(0x[0-9a-f]+\)$", line) or re.match(r"(/\S+) \(0x[0-9a-f]+\)$", line)
        if m:
            p = m.group(1)
            libs.append((p, Path(os.path.realpath(p))))
        elif "=> not found" in line:
            raise RunnerError(f"{binary}: shared library not found on the host: {line}")
    return libs


# --------------------------------------------------------------------------- cpio

class Cpio:
    """Minimal writer of the newc cpio format that the kernel unpacks as initramfs.

    Entries are kept by path and written parents-first; device nodes need no root."""

    def __init__(self) -> None:
        self.entries: dict[str, tuple[int, bytes | Path, int]] = {}

    def _parents(self, path: str) -> None:
        parts = path.split("/")[:-1]
        for i in range(1, len(parts) + 1):
            d = "/".join(parts[:i])
            if d and d not in self.entries:
                self.entries[d] = (stat.S_IFDIR | 0o755, b"", 0)

    @staticmethod
    def _norm(path: str) -> str:
        path = os.path.normpath("/" + path).lstrip("/")
        if not path or path.startswith(".."):
            raise RunnerError(f"bad guest path: {path!r}")
        return path

    def dir(self, path: str, mode: int = 0o755) -> None:
        path = self._norm(path)
        self._parents(path)
        self.entries[path] = (stat.S_IFDIR | mode, b"", 0)

    def file(self, path: str, data: bytes | Path, mode: int = 0o644) -> None:
        path = self._norm(path)
        self._parents(path)
        self.entries[path] = (stat.S_IFREG | mode, data, 0)

    def symlink(self, path: str, target: str) -> None:
        path = self._norm(path)
        self._parents(path)
        self.entries[path] = (stat.S_IFLNK | 0o777, target.encode(), 0)

    def chardev(self, path: str, major: int, minor: int, mode: int = 0o600) -> None:
        path = self._norm(path)
        self._parents(path)
        self.entries[path] = (stat.S_IFCHR | mode, b"", (major << 8) | minor)

    def tree(self, guest_dir: str, host_dir: Path) -> None:
        self.dir(guest_dir, stat.S_IMODE(host_dir.stat().st_mode))
        for root, dirs, files in os.walk(host_dir):
            rel = os.path.relpath(root, host_dir)
            gbase = guest_dir if rel == "." else f"{guest_dir}/{rel}"
            for d in dirs:
                p = Path(root, d)
                if p.is_symlink():
                    self.symlink(f"{gbase}/{d}", os.readlink(p))
                else:
                    self.dir(f"{gbase}/{d}", stat.S_IMODE(p.stat().st_mode))
            for fn in files:
                p = Path(root, fn)
                if p.is_symlink():
                    self.symlink(f"{gbase}/{fn}", os.readlink(p))
                else:
                    self.file(f"{gbase}/{fn}", p, stat.S_IMODE(p.stat().st_mode))

    def write(self, out) -> None:
        def emit(ino, mode, data, rdev, name):
            nb = name.encode() + b"\0"
            hdr = "070701" + "".join(
                f"{v:08x}" for v in (ino, mode, 0, 0, 2 if stat.S_ISDIR(mode) else 1, 0, len(data),
                                     0, 0, rdev >> 8, rdev & 0xFF, len(nb), 0))
            out.write(hdr.encode() + nb)
            out.write(b"\0" * (-(110 + len(nb)) % 4))
            out.write(data)
            out.write(b"\0" * (-len(data) % 4))

        for ino, path in enumerate(sorted(self.entries), start=1):
            mode, data, rdev = self.entries[path]
            if isinstance(data, Path):
                data = data.read_bytes()
            emit(ino, mode, data, rdev, path)
        emit(0, 0, b"", 0, "TRAILER!!!")

    def write_gz(self, path: Path, level: int = 6) -> None:
        with open(path, "wb") as raw:
            with gzip.GzipFile(fileobj=raw, mode="wb", compresslevel=level, mtime=0) as gz:
                self.write(gz)
            # Zero padding to 4 bytes; the kernel skips zeros between archives.
            raw.write(b"\0" * (-raw.tell() % 4))


# --------------------------------------------------------------------------- kernel

def has_pvh_note(elf: bytes) -> bool:
    """True if a 64-bit ELF kernel has the Xen PVH entry note QEMU needs for -kernel."""
    if elf[:5] != b"\x7fELF\x02":
        return False
    phoff, = struct.unpack_from("<Q", elf, 0x20)
    phentsize, phnum = struct.unpack_from("<HH", elf, 0x36)
    for i in range(phnum):
        p_type, _flags, p_offset, _va, _pa, p_filesz = struct.unpack_from("<IIQQQQ", elf, phoff + i * phentsize)
        if p_type != 4:  # PT_NOTE
            continue
        off, end = p_offset, p_offset + p_filesz
        while off + 12 <= end:
            namesz, descsz, ntype = struct.unpack_from("<III", elf, off)
            name = elf[off + 12: off + 12 + namesz].rstrip(b"\0")
            if name == b"Xen" and ntype == 18:  # XEN_ELFNOTE_PHYS32_ENTRY
                return True
            off += 12 + ((namesz + 3) & ~3) + ((descsz + 3) & ~3)
    return False


def extract_vmlinux(vmlinuz: Path) -> bytes | None:
    """The uncompressed ELF kernel inside a bzImage whose payload is XZ, else None."""
    data = vmlinuz.read_bytes()
    start = 0
    while (pos := data.find(XZ_MAGIC, start)) >= 0:
        start = pos + 1
        try:
            elf = lzma.LZMADecompressor(format=lzma.FORMAT_XZ).decompress(data[pos:])
        except lzma.LZMAError:
            continue
        if elf[:4] == b"\x7fELF":
            return elf
    return None


class Cache:
    def __init__(self, root: Path):
        self.root = root
        self.kernels = root / "kernels"
        self.initrds = root / "initrd"
        self.tmp = root / "tmp"
        self.lock = root / ".lock"

    def mktemp(self, prefix: str) -> Path:
        self.tmp.mkdir(parents=True, exist_ok=True)
        return Path(tempfile.mkdtemp(prefix=prefix, dir=self.tmp))

    # -- kernel -------------------------------------------------------------------
    def cached_kernels(self) -> list[Path]:
        if not self.kernels.is_dir():
            return []
        ks = [k for k in self.kernels.iterdir() if (k / "meta.json").is_file()]
        return sorted(ks, key=lambda k: (k / "meta.json").stat().st_mtime)

    @staticmethod
    def resolve_package() -> tuple[str, str]:
        out = run(["apt-cache", "depends", META_PACKAGE]).stdout
        m = re.search(r"Depends:\s*(linux-image-\S+)", out)
        if not m:
            raise RunnerError(
                f"`apt-cache depends {META_PACKAGE}` names no kernel package "
                "(run `apt-get update` first?)")
        return m.group(1), Cache.package_version(m.group(1))

    @staticmethod
    def package_version(pkg: str) -> str:
        out = run(["apt-cache", "show", "--no-all-versions", pkg]).stdout
        m = re.search(r"^Version:\s*(\S+)", out, re.M)
        if not m:
            raise RunnerError(f"`apt-cache show {pkg}` gives no version (run `apt-get update` first?)")
        return m.group(1)

    def kernel(self, package: str | None, refresh: bool) -> Path:
        """Directory with vmlinux (or vmlinuz), the modules and meta.json."""
        if package is None and not refresh:
            have = self.cached_kernels()
            if have:
                return have[-1]
        if package is None:
            package, version = self.resolve_package()
        else:
            version = self.package_version(package)
        final = self.kernels / f"{package}_{version}"
        if (final / "meta.json").is_file():
            os.utime(final / "meta.json")  # newest used becomes the default
            return final
        with locked(self.lock):
            if (final / "meta.json").is_file():
                return final
            self._fetch_kernel(package, version, final)
        return final

    def _fetch_kernel(self, package: str, version: str, final: Path) -> None:
        t0 = time.monotonic()
        for old in self.tmp.glob("kernel-*") if self.tmp.is_dir() else []:
            if time.time() - old.stat().st_mtime > 3600:  # left by a killed fetch
                shutil.rmtree(old, ignore_errors=True)
        work = self.mktemp("kernel-")
        try:
            log(f"fetching {package} {version} (once; cached in {self.root})")
            run(["apt-get", "download", f"{package}={version}"], cwd=work)
            debs = list(work.glob("*.deb"))
            if len(debs) != 1:
                raise RunnerError(f"apt-get download left {len(debs)} .deb files in {work}")
            x = work / "x"
            run(["dpkg-deb", "-x", str(debs[0]), str(x)])
            vmlinuzes = sorted((x / "boot").glob("vmlinuz-*"))
            moddirs = sorted((x / "lib" / "modules").glob("*"))
            if len(vmlinuzes) != 1 or len(moddirs) != 1:
                raise RunnerError(f"{debs[0].name}: expected one vmlinuz and one module tree")
            kver = moddirs[0].name
            out = work / "out"
            (out / "modules").mkdir(parents=True)
            for name, rel in REQUIRED_MODULES + EXTRA_MODULES:
                src = moddirs[0] / rel
                if not src.is_file():
                    if (name, rel) in REQUIRED_MODULES:
                        raise RunnerError(f"{debs[0].name} lacks {rel}")
                    continue
                shutil.copyfile(src, out / "modules" / f"{name}.ko")
            for cfg in (x / "boot").glob("config-*"):
                shutil.copyfile(cfg, out / "config")
            vmlinux = extract_vmlinux(vmlinuzes[0])
            if vmlinux is not None and has_pvh_note(vmlinux):
                (out / "vmlinux").write_bytes(vmlinux)
                kernel_file = "vmlinux"
            else:
                log("no XZ-compressed PVH ELF inside vmlinuz; booting the bzImage (slower)")
                shutil.copyfile(vmlinuzes[0], out / "vmlinuz")
                kernel_file = "vmlinuz"
            meta = {"package": package, "version": version, "release": kver,
                    "kernel": kernel_file, "format": FORMAT_VERSION}
            (out / "meta.json").write_text(json.dumps(meta, indent=1) + "\n")
            final.parent.mkdir(parents=True, exist_ok=True)
            if final.exists():  # leftover without meta.json from an older crash
                shutil.rmtree(final)
            os.rename(out, final)  # atomic: readers see all or nothing
            log(f"kernel {kver} ready in {time.monotonic() - t0:.1f} s")
        finally:
            shutil.rmtree(work, ignore_errors=True)

    # -- base initramfs -----------------------------------------------------------
    def base_initrd(self, kdir: Path) -> Path:
        meta = json.loads((kdir / "meta.json").read_text())
        busybox = shutil.which("busybox")
        if not busybox:
            raise RunnerError("busybox not found on the host (apt-get install busybox-static)")
        busybox = Path(os.path.realpath(busybox))
        if shared_libs(busybox):
            raise RunnerError(f"{busybox} is not static (apt-get install busybox-static)")
        tools = []
        for t in CAN_UTILS:
            p = shutil.which(t)
            if not p:
                raise RunnerError(f"{t} not found on the host (apt-get install can-utils)")
            tools.append(Path(os.path.realpath(p)))
        libs = {}
        for t in tools:
            for gpath, hpath in shared_libs(t):
                libs[gpath] = hpath

        h = hashlib.sha256()
        h.update(f"{FORMAT_VERSION}\n{kdir.name}\n".encode())
        h.update(GUEST_INIT.read_bytes())
        for p in [busybox, *tools, *libs.values()]:
            st = p.stat()
            h.update(f"{p}\n{st.st_size}\n{st.st_mtime_ns}\n".encode())
        final = self.initrds / f"base-{h.hexdigest()[:16]}.cpio.gz"
        if final.is_file():
            return final
        with locked(self.lock):
            if final.is_file():
                return final
            c = Cpio()
            for d in ["proc", "sys", "dev", "run", "root", "etc",
                      "usr/local/bin", "vcan-vm"]:
                c.dir(d)
            c.dir("tmp", 0o1777)
            c.chardev("dev/console", 5, 1)
            c.chardev("dev/null", 1, 3, 0o666)
            c.file("init", GUEST_INIT, 0o755)
            c.file("bin/busybox", busybox, 0o755)
            applets = run([str(busybox), "--list-full"]).stdout.split()
            for a in applets:
                if a != "bin/busybox":
                    c.symlink(a, "/bin/busybox")
            for t in tools:
                c.file(f"usr/bin/{t.name}", t, 0o755)
            for gpath, hpath in libs.items():
                c.file(gpath, hpath, 0o755)
            for ko in sorted((kdir / "modules").glob("*.ko")):
                c.file(f"lib/modules/{meta['release']}/{ko.name}", ko, 0o644)
            c.file("etc/passwd", b"root:x:0:0:root:/root:/bin/sh\n")
            c.file("etc/group", b"root:x:0:\n")
            c.file("etc/hosts", b"127.0.0.1 localhost\n")
            self.initrds.mkdir(parents=True, exist_ok=True)
            tmp = self.initrds / f".{final.name}.{os.getpid()}.tmp"
            c.write_gz(tmp)
            os.rename(tmp, final)
        return final


# --------------------------------------------------------------------------- files

def parse_file_spec(spec: str) -> tuple[Path, str]:
    """HOST_PATH[:GUEST_PATH]; GUEST_PATH defaults to /usr/local/bin/<basename>, and one
    ending in '/' is a directory that receives <basename>."""
    host, guest = spec, None
    if ":" in spec:
        h, g = spec.rsplit(":", 1)
        if g.startswith("/"):
            host, guest = h, g
    hp = Path(host)
    if not hp.exists():
        raise RunnerError(f"--file {spec}: {host} does not exist")
    if guest is None:
        guest = f"/usr/local/bin/{hp.name}"
    elif guest.endswith("/"):
        guest = guest + hp.name
    return hp.resolve(), guest


def run_segment(files: list[tuple[Path, str]], command: list[str], env: list[str],
                fault: str | None, out: Path) -> None:
    c = Cpio()
    have_libs: set[str] = set()
    for hp, guest in files:
        if hp.is_dir():
            c.tree(guest, hp)
            continue
        c.file(guest, hp, stat.S_IMODE(hp.stat().st_mode))
        if is_elf(hp) and os.access(hp, os.X_OK):
            for gpath, lib in shared_libs(hp):
                if gpath not in have_libs:  # libc and ld.so are in the base already; same files
                    have_libs.add(gpath)
                    c.file(gpath, lib, 0o755)
    c.file("vcan-vm/cmd.sh", ("exec " + shlex.join(command) + "\n").encode())
    lines = []
    for e in env:
        name, _, value = e.partition("=")
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) or "=" not in e:
            raise RunnerError(f"--env {e!r}: expected NAME=VALUE")
        lines.append(f"export {name}={shlex.quote(value)}\n")
    c.file("vcan-vm/env.sh", "".join(lines).encode())
    if fault:
        c.file("vcan-vm/fault", fault.encode())
    c.write_gz(out, level=1)


# --------------------------------------------------------------------------- accelerator

# A /dev/kvm that opens is no proof that a guest runs (nested virtualisation: the guest
# hangs with an empty console, and "-accel kvm -accel tcg" does not fall back, since KVM
# opened fine). So a short probe boot decides, once per machine boot: the kernel under
# KVM alone must reach /init (its "booted" marker) within a few seconds, else TCG.
ACCEL_ENV = "FUELPUMP_VCAN_ACCEL"                  # tcg | kvm: no probe
PROBE_ACCEL_ENV = "FUELPUMP_VCAN_PROBE_ACCEL"      # tests: the accelerator the probe tries
PROBE_DEADLINE_ENV = "FUELPUMP_VCAN_PROBE_DEADLINE_S"  # tests: the probe's deadline (0: fails at once)
PROBE_DEADLINE_S = 8.0  # a working KVM boot reaches /init in about a second


def machine_key(extra: str) -> str:
    """Same machine, same boot, same QEMU and guest kernel: same answer."""
    h = hashlib.sha256()
    try:
        boot_id = Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        boot_id = "no-boot-id"
    qemu = shutil.which("qemu-system-x86_64") or ""
    qstat = os.stat(qemu) if qemu else None
    h.update(f"{socket.gethostname()}\n{os.uname().release}\n{boot_id}\n{qemu}\n"
             f"{qstat.st_mtime_ns if qstat else 0}\n{extra}\n".encode())
    return h.hexdigest()[:16]


def probe_kvm(kernel: Path, base: Path, accel: str, deadline_s: float, workdir: Path) -> tuple[bool, str]:
    """Boots the kernel under `accel` alone with the base initramfs and a no-op command;
    True if it reached /init within the deadline."""
    seg = workdir / "probe.cpio.gz"
    run_segment([], ["true"], [], None, seg)
    initrd = workdir / "probe-initrd.img"
    with open(initrd, "wb") as o:
        for part in (base, seg):
            with open(part, "rb") as i:
                shutil.copyfileobj(i, o)
    console = workdir / "probe-console.log"
    console.touch()
    if deadline_s <= 0:
        return False, "probe deadline 0 s"
    cmd = ["timeout", "--kill-after=2", f"{deadline_s:g}", "qemu-system-x86_64", "-accel", accel,
           "-machine", "pc", "-m", "256", "-nodefaults", "-display", "none", "-no-reboot",
           "-device", "isa-debug-exit,iobase=0xf4,iosize=0x04", "-serial", f"file:{console}",
           "-serial", "null", "-serial", "null", "-kernel", str(kernel), "-initrd", str(initrd),
           "-append", KERNEL_CMDLINE]
    t0 = time.monotonic()
    r = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True)
    took = time.monotonic() - t0
    markers = MARKER_RE.findall(console.read_text(errors="replace"))
    if "booted" in markers:
        return True, f"a probe guest reached /init in {took:.1f} s under -accel {accel}"
    if r.returncode in (124, 137):
        return False, f"a probe guest under -accel {accel} did not reach /init within {deadline_s:g} s"
    said = (r.stderr or r.stdout).strip().splitlines()
    return False, (f"a probe guest under -accel {accel} failed (exit {r.returncode})"
                   + (f": {said[-1]}" if said else ""))


def choose_accel(cache: "Cache", kernel: Path, base: Path) -> tuple[str, str]:
    """("kvm" | "tcg", why). FUELPUMP_VCAN_ACCEL overrides; else the cached or a new probe."""
    forced = os.environ.get(ACCEL_ENV, "")
    if forced:
        if forced not in ("kvm", "tcg"):
            raise RunnerError(f"{ACCEL_ENV}={forced!r}: expected tcg or kvm")
        return forced, f"{ACCEL_ENV}={forced}"
    if not os.access("/dev/kvm", os.R_OK | os.W_OK):
        return "tcg", "no usable /dev/kvm"
    accel = os.environ.get(PROBE_ACCEL_ENV, "kvm")
    try:
        deadline_s = float(os.environ.get(PROBE_DEADLINE_ENV, PROBE_DEADLINE_S))
    except ValueError:
        raise RunnerError(f"{PROBE_DEADLINE_ENV}: expected a number of seconds") from None
    if not deadline_s >= 0 or deadline_s > 600:
        raise RunnerError(f"{PROBE_DEADLINE_ENV}: expected a number of seconds in [0, 600]")
    key = machine_key(f"{kernel}\n{accel}\n{deadline_s:g}")
    result = cache.root / "accel" / f"probe-{key}.json"

    def cached() -> tuple[str, str] | None:
        try:
            d = json.loads(result.read_text())
            return d["accel"], d["why"] + " (cached probe)"
        except (OSError, ValueError, KeyError):
            return None

    if (c := cached()) is not None:
        return c
    # One probe at a time: concurrent runners wait here, then read the answer.
    with locked(cache.root / "accel" / ".lock"):
        if (c := cached()) is not None:
            return c
        work = cache.mktemp("probe-")
        try:
            ok, why = probe_kvm(kernel, base, accel, deadline_s, work)
        finally:
            shutil.rmtree(work, ignore_errors=True)
        choice = "kvm" if ok else "tcg"
        why = why if ok else f"KVM unusable: {why}"
        tmp = result.with_name(f".{result.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"accel": choice, "why": why}) + "\n")
        os.rename(tmp, result)  # atomic: a reader sees the whole answer or none
        return choice, why


# --------------------------------------------------------------------------- VM

class Follower(threading.Thread):
    """Copies a growing file to a stream while QEMU writes it (live output)."""

    def __init__(self, path: Path, sink, strip_cr: bool = False):
        super().__init__(daemon=True)
        self.path, self.sink, self.strip_cr = path, sink, strip_cr
        self.stop = threading.Event()
        self.data = bytearray()

    def run(self) -> None:
        while not self.path.exists() and not self.stop.is_set():
            time.sleep(0.02)
        with open(self.path, "rb") as f:
            while True:
                chunk = f.read(65536)
                if chunk:
                    self.data += chunk
                    if self.sink is not None:
                        try:
                            self.sink.write(chunk.replace(b"\r", b"") if self.strip_cr else chunk)
                            self.sink.flush()
                        except (BrokenPipeError, ValueError):  # reader went away (| head)
                            self.sink = None
                    continue
                if self.stop.is_set():
                    break
                time.sleep(0.02)


def run_vm(args, command: list[str]) -> int:
    for tool in ("qemu-system-x86_64", "timeout"):
        if not shutil.which(tool):
            raise RunnerError(f"{tool} not found on the host (apt-get install qemu-system-x86)")
    cache = Cache(args.cache)
    t0 = time.monotonic()
    kdir = cache.kernel(args.kernel_package or os.environ.get("FUELPUMP_VCAN_KERNEL"), args.refresh)
    meta = json.loads((kdir / "meta.json").read_text())
    base = cache.base_initrd(kdir)
    if args.prepare:
        print(f"vcan-vm: cache ready: {meta['package']} {meta['version']} "
              f"(kernel {meta['release']}) in {cache.root}")
        return 0

    files = [parse_file_spec(s) for s in args.file]
    rundir = Path(tempfile.mkdtemp(prefix="vcan-vm-"))
    try:
        seg = rundir / "run.cpio.gz"
        run_segment(files, command, args.env, args.fault, seg)
        initrd = rundir / "initrd.img"
        with open(initrd, "wb") as o:
            for part in (base, seg):
                with open(part, "rb") as i:
                    shutil.copyfileobj(i, o)
        t_prep = time.monotonic() - t0

        console, out, err = rundir / "console.log", rundir / "stdout.log", rundir / "stderr.log"
        for p in (console, out, err):
            p.touch()
        accel_name, accel_why = choose_accel(cache, kdir / meta["kernel"], base)
        log(f"accelerator: {accel_name} ({accel_why})")
        accel = ["-accel", accel_name]
        qemu = [
            "qemu-system-x86_64", *accel, "-machine", "pc", "-m", str(args.memory),
            "-nodefaults", "-display", "none", "-no-reboot",
            "-device", "isa-debug-exit,iobase=0xf4,iosize=0x04",
            "-serial", f"file:{console}", "-serial", f"file:{out}", "-serial", f"file:{err}",
            "-kernel", str(kdir / meta["kernel"]), "-initrd", str(initrd),
            "-append", " ".join([KERNEL_CMDLINE, *args.kernel_arg]),
        ]
        cmd = ["timeout", "--kill-after=5", str(args.timeout), *qemu]
        if args.verbose:
            log(f"kernel {meta['release']} ({meta['package']} {meta['version']}), "
                f"prepared in {t_prep:.2f} s")
            log("exec: " + shlex.join(cmd))
        followers = [Follower(out, sys.stdout.buffer, strip_cr=False),
                     Follower(err, sys.stderr.buffer, strip_cr=False),
                     Follower(console, sys.stderr.buffer if args.verbose else None)]
        for f in followers:
            f.start()
        t1 = time.monotonic()
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT)
        try:
            qemu_out, _ = proc.communicate(timeout=args.timeout + 30)
        except subprocess.TimeoutExpired:  # timeout(1) itself is stuck: last resort
            proc.kill()
            qemu_out, _ = proc.communicate()
        t_vm = time.monotonic() - t1
        for f in followers:
            f.stop.set()
        for f in followers:
            f.join()
        qrc = proc.returncode
        text = followers[2].data.decode(errors="replace")
        return verdict(args, qrc, text, qemu_out.decode(errors="replace"), t_prep, t_vm)
    finally:
        if args.keep:
            log(f"run directory kept: {rundir}")
        else:
            shutil.rmtree(rundir, ignore_errors=True)


def verdict(args, qrc: int, console: str, qemu_out: str, t_prep: float, t_vm: float) -> int:
    markers = MARKER_RE.findall(console)
    kv = dict(m.split("=", 1) if "=" in m else (m, "") for m in markers)

    def tail(n: int = 25) -> str:
        lines = [ln for ln in console.replace("\r", "").splitlines() if ln.strip()]
        return "\n".join("  | " + ln for ln in lines[-n:])

    if args.verbose:
        log(f"VM ran {t_vm:.2f} s (qemu exit {qrc}); markers: {markers}")
    panic = PANIC_RE.search(console)
    if panic:
        log(f"error: guest kernel panic: {panic.group(0).strip()}\n{tail(40)}")
        return EXIT_VM_DIED
    if "error" in kv:
        log(f"error: vcan setup failed in the guest: {kv['error']}\n{tail()}")
        return EXIT_VCAN_SETUP
    if qrc in (124, 137) and "rc" not in kv:
        where = "the command" if "begin" in kv else ("vcan setup" if "booted" in kv else "the guest boot")
        log(f"error: timeout: {where} did not finish within --timeout {args.timeout:g} s")
        if "begin" not in kv:
            log("guest console:\n" + tail())
        return EXIT_TIMEOUT
    if "rc" in kv:
        rc = int(kv["rc"])
        expect = (min(rc, 127) << 1) | 1
        if qrc != expect:
            log(f"error: command reported rc={rc} but QEMU exited {qrc} (expected {expect})"
                + (f"\n{qemu_out.strip()}" if qemu_out.strip() else ""))
            return EXIT_VM_DIED
        if args.verbose:
            log(f"command exit status {rc}; {t_prep:.2f} s preparation + {t_vm:.2f} s VM")
        return rc
    if qemu_out.strip():
        log(f"QEMU said: {qemu_out.strip()}")
    log(f"error: the VM ended (qemu exit {qrc}) without reporting the command's status\n{tail()}")
    return EXIT_VM_DIED


# --------------------------------------------------------------------------- native

def host_has_af_can() -> bool:
    try:
        s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    except (OSError, AttributeError):
        return False
    s.close()
    return True


SYS_NET = Path("/sys/class/net")


def try_run(cmd: list[str]) -> subprocess.CompletedProcess:
    """Run a host command, tolerating its absence (modprobe is not on every PATH)."""
    try:
        return subprocess.run(cmd, capture_output=True, text=True)
    except FileNotFoundError:
        return subprocess.CompletedProcess(cmd, 127, "", f"{cmd[0]}: not found")


def run_native(args, command: list[str]) -> int:
    """Run the command directly on the host's vcan0 (creating it when root)."""
    if not host_has_af_can():
        try_run(["modprobe", "-q", "can-raw"])
        if not host_has_af_can():
            raise RunnerError("--native: the host kernel refuses AF_CAN sockets (no CAN support); "
                              "drop --native to use the VM", EXIT_VCAN_SETUP)
    vcan0 = SYS_NET / "vcan0"
    if not vcan0.is_dir():
        try_run(["modprobe", "-q", "vcan"])
        r = try_run(["ip", "link", "add", "dev", "vcan0", "type", "vcan"])
        if r.returncode != 0 or not vcan0.is_dir():
            raise RunnerError(f"--native: no vcan0 and cannot create it: {r.stderr.strip()} "
                              "(as root: modprobe vcan; ip link add dev vcan0 type vcan)",
                              EXIT_VCAN_SETUP)
    if not int((vcan0 / "flags").read_text(), 16) & 1:
        r = try_run(["ip", "link", "set", "vcan0", "up"])
        if r.returncode != 0:
            raise RunnerError(f"--native: vcan0 is down and cannot be set up: {r.stderr.strip()}",
                              EXIT_VCAN_SETUP)
    if args.check:
        command = ["sh", "-c", CHECK_SCRIPT]
    env = os.environ.copy()
    for e in args.env:
        name, sep, value = e.partition("=")
        if not sep:
            raise RunnerError(f"--env {e!r}: expected NAME=VALUE")
        env[name] = value
    with tempfile.TemporaryDirectory(prefix="vcan-vm-native-") as bindir:
        for spec in args.file:
            hp, guest = parse_file_spec(spec)
            if guest == f"/usr/local/bin/{hp.name}":
                os.symlink(hp, Path(bindir, hp.name))
            elif Path(guest) != hp:
                raise RunnerError(f"--native: --file {spec}: an explicit GUEST_PATH is only "
                                  "supported in the VM (files are not copied onto the host)")
        env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
        try:
            rc = subprocess.run(command, env=env, stdin=subprocess.DEVNULL,
                                timeout=args.timeout).returncode
        except subprocess.TimeoutExpired:
            log(f"error: timeout: the command did not finish within --timeout {args.timeout:g} s")
            return EXIT_TIMEOUT
        except FileNotFoundError:
            log(f"error: {command[0]}: command not found")
            return 127
        except PermissionError:
            log(f"error: {command[0]}: permission denied")
            return 126
    if args.check and rc == 0:
        print("vcan-vm: OK (native)")
    return rc if rc >= 0 else 128 - rc  # killed by a signal: shell convention


# --------------------------------------------------------------------------- main

USAGE = """\
usage: tools/vcan-vm [options] -- COMMAND [ARGS...]
       tools/vcan-vm [options] --check
       tools/vcan-vm [options] --prepare

Boots a Debian kernel under QEMU with vcan0 up (MTU 72, CAN FD) and runs COMMAND
inside; its stdout/stderr and exit status become this runner's.

options:
  --cache DIR           cache of kernel and initramfs (default: $FUELPUMP_VCAN_CACHE,
                        else build/vcan-vm-cache under the repository root)
  --timeout S           limit for the whole VM run in seconds (default 120)
  --file HOST[:GUEST]   copy a file or directory into the guest; GUEST defaults to
                        /usr/local/bin/<basename> (on PATH); repeatable
  --env NAME=VALUE      export a variable to COMMAND; repeatable
  --memory MB           guest memory (default 512)
  --check               boot, verify vcan0 is up with MTU 72 and carries a frame
  --prepare             only fetch the kernel and build the initramfs cache
  --native              run COMMAND on the host's own vcan0 (host kernel with CAN only;
                        also FUELPUMP_VCAN_NATIVE=1)
  --kernel-package PKG  use this kernel package (default: the cached one, else
                        what linux-image-amd64 depends on; also $FUELPUMP_VCAN_KERNEL)
  --kernel-arg ARG      append ARG to the guest kernel command line; repeatable
  --refresh             look up linux-image-amd64 again even if a kernel is cached
  --keep                keep the run directory (initrd, serial logs) for debugging
  -v, --verbose         show the guest console and timings on stderr
  -h, --help            this text

exit status: COMMAND's own; else 120 guest kernel panic or VM died, 121 CAN modules or
vcan0 setup failed, 124 timeout, 125 runner error (usage, host tools, kernel fetch).
"""

CHECK_SCRIPT = r"""
set -e
mtu=$(cat /sys/class/net/vcan0/mtu)
[ "$mtu" = 72 ] || { echo "vcan0 MTU is $mtu, expected 72 (CAN FD)" >&2; exit 1; }
log=$(mktemp)
trap 'rm -f "$log"' EXIT
candump -L -n 1 -T 5000 vcan0 >"$log" &
pid=$!
i=0
until grep -q '^ *vcan0 ' /proc/net/can/rcvlist_all 2>/dev/null; do  # not "(vcan0: no entry)"
  i=$((i + 1)); [ $i -lt 200 ] || { echo "candump did not bind" >&2; exit 1; }
  sleep 0.02
done
cansend vcan0 5A1#11.22.33.44
wait $pid
grep -q ' vcan0 5A1#11223344$' "$log" || { echo "frame not seen:" >&2; cat "$log" >&2; exit 1; }
echo "vcan0 up, MTU $mtu, kernel $(uname -r); cansend -> candump OK"
"""


def parse_args(argv: list[str]):
    import argparse
    if "--" in argv:
        i = argv.index("--")
        opts, command = argv[:i], argv[i + 1:]
    else:
        opts, command = argv, []
    p = argparse.ArgumentParser(prog="tools/vcan-vm", add_help=False, usage=USAGE)
    p.add_argument("-h", "--help", action="store_true")
    p.add_argument("--cache", type=Path)
    p.add_argument("--timeout", type=float, default=120.0)
    p.add_argument("--file", action="append", default=[])
    p.add_argument("--env", action="append", default=[])
    p.add_argument("--memory", type=int, default=512)
    p.add_argument("--check", action="store_true")
    p.add_argument("--prepare", action="store_true")
    p.add_argument("--native", action="store_true")
    p.add_argument("--kernel-package")
    p.add_argument("--refresh", action="store_true")
    p.add_argument("--kernel-arg", action="append", default=[])
    p.add_argument("--keep", action="store_true")
    p.add_argument("-v", "--verbose", action="store_true")
    p.add_argument("--fault", choices=["skip-vcan", "panic"], help=argparse.SUPPRESS)
    args = p.parse_args(opts)
    if args.help:
        sys.stdout.write(USAGE)
        sys.exit(0)
    modes = int(args.check) + int(args.prepare) + int(bool(command))
    if modes != 1:
        p.error("give exactly one of: -- COMMAND..., --check, --prepare")
    if args.timeout <= 0:
        p.error("--timeout must be positive")
    if args.cache is None:
        env = os.environ.get("FUELPUMP_VCAN_CACHE")
        args.cache = Path(env) if env else REPO_ROOT / "build" / "vcan-vm-cache"
    args.cache = args.cache.resolve()
    if os.environ.get("FUELPUMP_VCAN_NATIVE", "") not in ("", "0"):
        args.native = True
    return args, command


def main(argv: list[str]) -> int:
    args, command = parse_args(argv)
    try:
        if args.native and args.prepare:
            print("vcan-vm: --native: nothing to prepare")
            return 0
        if args.native:
            return run_native(args, command)
        if args.check:
            script = "vcan-vm-check"
            with tempfile.TemporaryDirectory() as d:
                sp = Path(d, script)
                sp.write_text(CHECK_SCRIPT)
                args.file.append(f"{sp}:/vcan-vm/check.sh")
                rc = run_vm(args, ["sh", "/vcan-vm/check.sh"])
            if rc == 0:
                print("vcan-vm: OK")
            else:
                log(f"error: --check failed (exit {rc})")
            return rc
        return run_vm(args, command)
    except RunnerError as e:
        log(f"error: {e}")
        return e.code
    except KeyboardInterrupt:
        log("interrupted")
        return 130


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
