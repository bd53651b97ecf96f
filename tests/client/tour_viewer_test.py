#!/usr/bin/env python3
"""The tour viewer in a real browser: `taskseq solve JOB --html` for the UR5 and planar
examples, each page opened in headless Chromium (Debian's, WebGL through SwiftShader).

For each page the test reads back what the page drew (#viewer-state): every robot geometry
the model has, every obstacle and task of the job, frames played, no error on the console. It
then opens the page paused at a given frame, and takes a screenshot in which the robot's colour
must show. The screenshots stay in --out-dir to be looked at.
"""

import argparse
import html
import json
import os
import re
import struct
import subprocess
import sys
import tempfile
import zlib

ROBOT_RGB = (0xE8, 0x89, 0x2B)  # the viewer's robot material, before lighting


def run(cmd, **kwargs):
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=240, **kwargs)
    if done.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {done.returncode}:\n{done.stderr[-3000:]}")
    return done.stdout


class Browser:
    """Headless Chromium with its own profile, WebGL in software."""

    def __init__(self, chromium, profile):
        self.base = [chromium, '--headless', '--no-sandbox', '--disable-gpu',
                     '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                     f'--user-data-dir={profile}', '--window-size=1400,850',
                     '--virtual-time-budget=8000', '--hide-scrollbars']

    def state(self, url):
        dom = run(self.base + ['--dump-dom', url])
        found = re.search(r'<pre id="viewer-state">([^<]*)</pre>', dom)
        if not found or not found.group(1):
            sys.exit(f"FAIL: {url}: the page wrote no viewer state (did its scripts run?)")
        return json.loads(html.unescape(found.group(1)))

    def screenshot(self, url, png):
        run(self.base + [f'--screenshot={png}', url])
        return read_png(png)


def read_png(path):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit RGB or RGBA PNG."""
    with open(path, 'rb') as f:
        data = f.read()
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        sys.exit(f"FAIL: {path} is not a PNG")
    at, idat, header = 8, b'', None
    while at < len(data):
        length, kind = struct.unpack('>I4s', data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        if kind == b'IHDR':
            header = struct.unpack('>IIBBBBB', body)
        elif kind == b'IDAT':
            idat += body
        at += 12 + length
    width, height, depth, color, _, _, interlace = header
    if depth != 8 or color not in (2, 6) or interlace != 0:
        sys.exit(f"FAIL: {path}: PNG format {depth}-bit colour type {color} not read here")
    channels = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            left = line[i - channels] if i >= channels else 0
            up = previous[i]
            corner = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + left) & 0xFF
            elif kind == 2:
                line[i] = (line[i] + up) & 0xFF
            elif kind == 3:
                line[i] = (line[i] + (left + up) // 2) & 0xFF
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                line[i] = (line[i] + (left if pa <= pb and pa <= pc else up if pb <= pc else corner)) & 0xFF
        rows.append([tuple(line[x * channels:x * channels + 3]) for x in range(width)])
        previous = line
    return width, height, rows


def robot_pixels(rows):
    """Pixels whose hue is the robot's orange (lit or shaded)."""
    count = 0
    for row in rows:
        for r, g, b in row:
            if r > 120 and b < 0.55 * r and 0.4 * r < g < 0.8 * r:
                count += 1
    return count


def field(message, name):
    """A field of a job file, under its proto name or its JSON (lowerCamelCase) name."""
    camel = re.sub(r'_([a-z])', lambda m: m.group(1).upper(), name)
    return message.get(name, message.get(camel))


def model_geometries(cli, job, examples):
    """The robot's collision geometries as `taskseq model` counts them."""
    urdf = job['robot']['urdf']
    cmd = [cli, 'model', os.path.join(examples, urdf['path'])]
    if field(urdf, 'srdf_path'):
        cmd += ['--srdf', os.path.join(examples, field(urdf, 'srdf_path'))]
    cmd += ['--base', field(urdf, 'base_link'), '--tip', field(urdf, 'tip_link')]
    found = re.search(r'collision: (\d+) geometries', run(cmd))
    if not found:
        sys.exit("FAIL: taskseq model printed no geometry count")
    return int(found.group(1))


def check(name, condition, message):
    if not condition:
        sys.exit(f"FAIL: {name}: {message}")


def test_example(args, browser, name):
    job_path = os.path.join(args.examples, name + '.json')
    with open(job_path) as f:
        job = json.load(f)
    page = os.path.join(args.out_dir, name + '.html')
    result_path = os.path.join(args.out_dir, name + '.result.json')
    run([args.cli, 'solve', job_path, '--html', page, '--out', result_path],
        env=dict(os.environ, XDG_CACHE_HOME=os.path.join(args.out_dir, 'cache')))
    with open(result_path) as f:
        result = json.load(f)

    # Self-contained: nothing is fetched at view time.
    with open(page, encoding='utf-8') as f:
        text = f.read()
    check(name, not re.search(r'''(src|href)\s*=\s*["']?(https?:|//)''', text),
          "the page fetches something")
    check(name, '<link' not in text, "the page links a file")
    check(name, 'REVISION="111"' in text, "three.js (Debian's, r111) is not inlined")

    url = 'file://' + os.path.abspath(page)
    state = browser.state(url)
    check(name, state['ready'], f"the viewer did not finish building its scene: {state}")
    check(name, state['errors'] == [], f"console errors: {state['errors']}")
    robot = job['robot']
    want_geometries = (len(field(robot['planar'], 'link_lengths')) if 'planar' in robot
                       else model_geometries(args.cli, job, args.examples))
    check(name, state['robotGeometries'] == want_geometries,
          f"{state['robotGeometries']} robot geometries drawn, the model has {want_geometries}")
    check(name, state['obstacles'] == len(job.get('obstacles', [])),
          f"{state['obstacles']} obstacles drawn, the job has {len(job.get('obstacles', []))}")
    check(name, state['tasks'] == len(job['tasks']),
          f"{state['tasks']} tasks drawn, the job has {len(job['tasks'])}")
    check(name, state['meshes'] >= state['robotGeometries'] + state['obstacles'],
          f"{state['meshes']} meshes for {state['robotGeometries']} + {state['obstacles']} shapes")
    # Frames no joint step apart above 0.02 rad, at most 12,000 (README): the tour's travel, the
    # largest joint step between its waypoints summed, bounds their number from below.
    path = [q['values'] for leg in result['legs'] for q in leg.get('path', [])]
    travel = sum(max(abs(a - b) for a, b in zip(p, q)) for p, q in zip(path, path[1:]))
    least = min(12000, int(travel / 0.02))
    check(name, least <= state['frames'] <= 12000,
          f"{state['frames']} frames for a tour of {travel:.3f} rad (at least {least})")
    check(name, state['playing'] and state['framesPlayed'] > 0 and state['frame'] > 0,
          f"the tour did not play: {state}")

    # Paused at a frame (the scrub bar's state, set from the address).
    frame = state['frames'] // 2
    paused = browser.state(f'{url}?play=0&frame={frame}')
    check(name, paused['errors'] == [], f"console errors when paused: {paused['errors']}")
    check(name, not paused['playing'] and paused['framesPlayed'] == 0 and paused['frame'] == frame,
          f"paused at frame {frame}, the page shows {paused}")

    # Tasks as points (the page's way beyond 1,500 tasks), asked for here by the address.
    points = browser.state(f'{url}?play=0&frame={frame}&markers=0')
    check(name, points['ready'] and points['errors'] == [] and points['tasks'] == len(job['tasks']),
          f"tasks drawn as points: {points}")

    png = os.path.join(args.out_dir, name + '.png')
    width, height, rows = browser.screenshot(f'{url}?play=0&frame={frame}', png)
    check(name, (width, height) == (1400, 850), f"screenshot is {width}x{height}")
    orange = robot_pixels(rows)
    check(name, orange > 400, f"the robot does not show in {png} ({orange} pixels of its colour)")
    colours = len({pixel for row in rows[::8] for pixel in row[::8]})
    check(name, colours > 50, f"{png} is nearly blank ({colours} colours)")
    print(f"{name}: {state['robotGeometries']} robot geometries, {state['obstacles']} obstacles, "
          f"{state['tasks']} tasks, {state['frames']} frames, {state['framesPlayed']} played, "
          f"no console error; {png}: {orange} robot pixels, {colours} colours in a 1/64 sample")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--cli', required=True)
    parser.add_argument('--chromium', required=True)
    parser.add_argument('--examples', required=True)
    parser.add_argument('--out-dir', required=True)
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    with tempfile.TemporaryDirectory() as profile:
        browser = Browser(args.chromium, profile)
        for name in ('ur5_table', 'planar_rr'):
            test_example(args, browser, name)
    print("PASS")


if __name__ == '__main__':
    main()
