// Builds a self-contained, offline replay page from viewer.html.in: the reference implementation
// of the substitution that `hitflux-sim view REPLAY --output FILE.html` mirrors.
//
// usage: node build_html.mjs OUT.html REPLAY1.json [REPLAY2.json]
//
// Each placeholder line of the template (the line, exactly, with nothing else on it) is replaced:
//   /*@THREE_MODULE@*/  by node_modules/three/build/three.module.min.js
//   /*@REPLAYS@*/       by the JSON array of the replays, with every '<' written as \u003c
//   /*@VIEWER@*/        by viewer.js
// The inserted texts sit inside <script> elements, so none may contain "</script" or "<!--"
// (case-insensitive); the build fails if one does.

import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const usage = 'usage: node build_html.mjs OUT.html REPLAY1.json [REPLAY2.json]';
const here = dirname(fileURLToPath(import.meta.url));
const read = (path) => readFileSync(path, 'utf8');

// Checks the replay's identity and the consistency the viewer relies on; throws with the file name.
function checkReplay(replay, file) {
  const fail = (what) => { throw new Error(`${file}: ${what}`); };
  if (replay === null || typeof replay !== 'object' || Array.isArray(replay)) fail('not a JSON object');
  if (replay.format !== 'hitflux-replay') fail(`format is ${JSON.stringify(replay.format)}, not "hitflux-replay"`);
  if (replay.version !== 1) fail(`version ${JSON.stringify(replay.version)} is not supported (1 is)`);
  if (!replay.frames || !Array.isArray(replay.frames.time)) fail('frames.time is missing');
}

// Text safe to embed in a <script> element: fails on a sequence that would end or confuse it.
function scriptSafe(text, what) {
  const match = /<\/script|<!--/i.exec(text);
  if (match) throw new Error(`${what} contains "${match[0]}" and cannot be embedded in a <script> element`);
  return text;
}

// Replaces each placeholder line of the template; every placeholder must occur exactly once.
function fillTemplate(template, replacements) {
  const lines = template.split('\n');
  for (const [placeholder, text] of Object.entries(replacements)) {
    const indices = lines.flatMap((line, i) => (line.replace(/\r$/, '') === placeholder ? [i] : []));
    if (indices.length !== 1) {
      throw new Error(`viewer.html.in: ${placeholder} must stand alone on exactly one line (found ${indices.length})`);
    }
    lines[indices[0]] = text;
  }
  return lines.join('\n');
}

function main(argv) {
  if (argv.length < 2 || argv.length > 3) throw new Error('expected an output file and one or two replays');
  const [out, ...replayFiles] = argv;
  const replays = replayFiles.map((file) => {
    let replay;
    try {
      replay = JSON.parse(read(file));
    } catch (error) {
      throw new Error(`${file}: ${error.message}`);
    }
    checkReplay(replay, file);
    return replay;
  });

  const three = read(`${here}/node_modules/three/build/three.module.min.js`);
  const html = fillTemplate(read(`${here}/viewer.html.in`), {
    '/*@THREE_MODULE@*/': scriptSafe(three, 'three.module.min.js'),
    '/*@REPLAYS@*/': JSON.stringify(replays).replace(/</g, '\\u003c'),
    '/*@VIEWER@*/': scriptSafe(read(`${here}/viewer.js`), 'viewer.js'),
  });
  mkdirSync(dirname(out), { recursive: true });
  writeFileSync(out, html);
  console.log(`wrote ${out} (${(html.length / 1024).toFixed(0)} KiB, ${replays.length} replay${replays.length > 1 ? 's' : ''})`);
}

try {
  main(process.argv.slice(2));
} catch (error) {
  console.error(`build_html: ${error.message}\n${usage}`);
  process.exit(1);
}
