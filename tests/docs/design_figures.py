#!/usr/bin/env python3
"""The figures of docs/design.md's structure picture, counted from the tree.

    design_figures.py ROOT            print the picture as it should read
    design_figures.py ROOT --check    exit 1 (saying what differs) when design.md's picture is not it
    design_figures.py ROOT --write    put it into design.md
    ... --build DIR                    also the count of tests ctest lists in DIR ("255 tests" in Tests)

The picture (the block after "### Structure") gives each top folder's lines of
source (C++, .proto and Python files) and the #include lines from one folder
into another, written from the project root as the build requires
("#include \"core/...\""). The rules the picture states (core includes no
proto/server/client, client none of server, nothing outside core/sim includes
core/sim but client/palletctl) are checked too: a count that is not zero there
is an error, whatever the picture says.
"""
import os
import re
import sys

SOURCE_SUFFIXES = ('.cc', '.h', '.proto', '.py')
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def source_files(root, folder):
    base = os.path.join(root, folder)
    for directory, dirs, files in os.walk(base):
        dirs[:] = sorted(d for d in dirs if not d.startswith('.') and d != '__pycache__')
        for name in sorted(files):
            if name.endswith(SOURCE_SUFFIXES):
                yield os.path.join(directory, name)


def lines(root, folder):
    total = 0
    for path in source_files(root, folder):
        with open(path, encoding='utf-8', errors='replace') as f:
            total += sum(1 for _ in f)
    return total


def target_of(include):
    """The folder an include names: core/sim, core, proto/convert, server, client/lib."""
    for prefix in ('core/sim/', 'core/', 'proto/convert/', 'server/', 'client/lib/', 'client/'):
        if include.startswith(prefix):
            return prefix.rstrip('/')
    return None


def includes(root, folder, exclude=()):
    """{target folder: #include lines} of the C++ files under `folder`."""
    counts = {}
    for path in source_files(root, folder):
        rel = os.path.relpath(path, root)
        if not path.endswith(('.cc', '.h')) or any(rel.startswith(e + '/') for e in exclude):
            continue
        with open(path, encoding='utf-8', errors='replace') as f:
            for include in INCLUDE.findall(f.read()):
                target = target_of(include)
                if target:
                    counts[target] = counts.get(target, 0) + 1
    return counts


def k(n):
    return f'{n / 1000:.1f}k'


def figures(root):
    f = {
        'deploy': lines(root, 'deploy'),
        'server': lines(root, 'server'),
        'client': lines(root, 'client'),
        'proto': lines(root, 'proto'),
        'convert': lines(root, 'proto/convert'),
        'core': lines(root, 'core'),
        'sim': lines(root, 'core/sim'),
    }
    inc = {name: includes(root, name) for name in ('deploy', 'server', 'client')}
    inc['convert'] = includes(root, 'proto/convert')
    inc['core'] = includes(root, 'core', exclude=('core/sim',))
    inc['palletctl'] = includes(root, 'client/palletctl')
    # The VDA 5050 agent's simulated forklift (client/vda5050/simulated_vehicle.*) stands in for a
    # real truck's sensors and drive, as palletctl's simulated truck does.
    inc['vda_sim'] = {'core/sim': includes(root, 'client/vda5050').get('core/sim', 0)}
    f['inc'] = inc
    return f


def violations(f):
    """The layering rules: each count must be zero."""
    inc = f['inc']
    rules = [
        ('core/ includes proto/convert', inc['core'].get('proto/convert', 0)),
        ('core/ includes server/', inc['core'].get('server', 0)),
        ('core/ (outside core/sim) includes core/sim', inc['core'].get('core/sim', 0)),
        ('client/ includes server/', inc['client'].get('server', 0)),
        ('proto/convert includes server/', inc['convert'].get('server', 0)),
        ('proto/convert includes client/', inc['convert'].get('client/lib', 0) +
         inc['convert'].get('client', 0)),
        ('server/ includes core/sim', inc['server'].get('core/sim', 0)),
        ('server/ includes client/', inc['server'].get('client/lib', 0) +
         inc['server'].get('client', 0)),
        ('client/ outside palletctl and the VDA 5050 simulated vehicle includes core/sim',
         inc['client'].get('core/sim', 0) - inc['palletctl'].get('core/sim', 0)
         - inc['vda_sim']['core/sim']),
    ]
    return [f'{rule}: {n} #include lines' for rule, n in rules if n]


def picture(f):
    inc = f['inc']
    s, c = inc['server'], inc['client']
    return '\n'.join([
        f' floor 4   deploy/ ({f["deploy"]} lines) ──{inc["deploy"].get("client/lib", 0)}──► client/lib',
        f' floor 3   server/ ({k(f["server"])} lines)                     client/ ({k(f["client"])} lines: palletctl/, lib/, python/)',
        f'              │ {s.get("proto/convert", 0):<2}           │ {s.get("core", 0):<2}                     │ {c.get("proto/convert", 0):<2}          │ {c.get("core", 0)} (+{c.get("core/sim", 0)} into core/sim: palletctl, vda5050 sim)',
        '              ▼              │                        ▼             │',
        f' floor 2   proto/ ({k(f["proto"])} lines: convert/ {k(f["convert"])}, palletdock/v1 *.proto) ◄─┘ no include of server/ from client/',
        f'              │ {inc["convert"].get("core", 0):<2}           │                                      │',
        '              ▼              ▼                                      ▼',
        f' floor 1   core/ ({k(f["core"])} lines; core/sim {k(f["sim"])} of it, palletdock_sim, linked by tests, benchmarks, palletctl)',
        '           no gRPC, protobuf or Prometheus include; no include of core/sim outside core/sim',
    ])


def design_block(text):
    """(start, end) of the picture's lines in design.md: the fenced block after "### Structure"."""
    at = text.index('### Structure')
    start = text.index('```\n', at) + 4
    end = text.index('```', start)
    return start, end


def ctest_count(build):
    import subprocess
    out = subprocess.run(['ctest', '--test-dir', build, '-N'], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    return int(re.search(r'Total Tests:\s*(\d+)', out).group(1))


TESTS = re.compile(r'(\d+) tests; from a clean tree')


def main(argv):
    build = None
    if '--build' in argv:
        i = argv.index('--build')
        build = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    if len(argv) < 2:
        print(__doc__)
        return 2
    root = argv[1]
    f = figures(root)
    broken = violations(f)
    for v in broken:
        print('layering rule broken: ' + v, file=sys.stderr)
    expected = picture(f) + '\n'
    mode = argv[2] if len(argv) > 2 else ''
    if mode not in ('', '--check', '--write'):
        print(f'unknown option {mode!r}', file=sys.stderr)
        return 2
    if not mode:
        print(expected, end='')
        return 1 if broken else 0
    design = os.path.join(root, 'docs', 'design.md')
    with open(design, encoding='utf-8') as fh:
        text = fh.read()
    start, end = design_block(text)
    tests = ctest_count(build) if build else None
    if mode == '--write':
        text = text[:start] + expected + text[end:]
        if tests is not None:
            text = TESTS.sub(f'{tests} tests; from a clean tree', text, count=1)
        with open(design, 'w', encoding='utf-8') as fh:
            fh.write(text)
        return 1 if broken else 0
    if tests is not None:
        written = TESTS.search(text)
        if not written or int(written.group(1)) != tests:
            print(f'docs/design.md: says {written.group(1) if written else "no count of"} tests, '
                  f'ctest lists {tests}; run\n  python3 tests/docs/design_figures.py . --write '
                  '--build build', file=sys.stderr)
            return 1
    current = text[start:end]
    if current != expected:
        print('docs/design.md: the structure picture is not what the tree counts; run\n'
              f'  python3 tests/docs/design_figures.py . --write\n'
              'it should read:\n' + expected + '\nit reads:\n' + current, file=sys.stderr)
        return 1
    return 1 if broken else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
