// The README and the manual (docs/) against the tree they describe: the README stays a front
// door, every link and every path they or a code comment name exists, no comment cites a
// document outside the repository, and every `lakewatch SUBCOMMAND --flag` they show is a
// subcommand and a flag its --help lists.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const binary = process.env.LAKEWATCH_BINARY || join(root, 'build/lakewatch');
const read = (path) => readFileSync(join(root, path), 'utf8');
const tracked = execFileSync('git', ['ls-files'], { cwd: root, encoding: 'utf8' })
  .split('\n')
  .filter(Boolean);
const manual = [
  'README.md',
  ...readdirSync(join(root, 'docs'))
    .filter((f) => f.endsWith('.md'))
    .map((f) => `docs/${f}`),
];
const sources = tracked.filter((f) => /\.(cc|h|js|mjs)$/.test(f) || /(^|\/)CMakeLists\.txt$/.test(f));

// Paths as this project writes them: a top-level folder of the product, then a file or folder.
const PATH =
  /(?<![\w.\/-])((?:engine|server|web|maps|configs|policies|tests|bench|scripts|docs|experiments)\/[\w.\-\/*{},]*[\w\-*}])/g;
// Names that stand for something made at run time or for a family of files.
const isPattern = (p) => /[*{}]|\bNAME\b|\bDIR\b|\bOUT\b|\bBUILD\b|\bX\b|\bK\b|\bTARGET\b|\.\.\.$/.test(p);

function missingPaths(text, base) {
  const missing = new Set();
  for (const [, path] of text.matchAll(PATH)) {
    if (isPattern(path)) continue;
    const candidates = [join(root, path), join(root, base, path)];
    if (!candidates.some((c) => existsSync(c))) missing.add(path);
  }
  return [...missing];
}

test('the README is a front door of at most 300 lines that links every page of the manual', () => {
  const readme = read('README.md');
  assert.ok(readme.split('\n').length <= 300, `README.md has ${readme.split('\n').length} lines`);
  for (const page of manual.filter((p) => p.startsWith('docs/') && p !== 'docs/README.md'))
    assert.ok(readme.includes(`](${page})`), `README.md does not link ${page}`);
});

test('every file of configs/ is one the manual tells users to run', () => {
  const text = manual.map(read).join('\n');
  const unnamed = tracked.filter((f) => f.startsWith('configs/') && !text.includes(f));
  assert.deepEqual(unnamed, [], 'configs/ holds what users run; experiments go to experiments/');
});

test('every relative link of the README and the manual leads to a file', () => {
  const broken = [];
  for (const page of manual) {
    for (const [, target] of read(page).matchAll(/\]\(([^)\s]+)\)/g)) {
      if (/^(https?:|#|mailto:)/.test(target)) continue;
      const file = target.split('#')[0];
      if (!existsSync(join(root, dirname(page), file))) broken.push(`${page}: ${target}`);
    }
  }
  assert.deepEqual(broken, []);
});

test('every path the README, the manual and the code comments name exists', () => {
  const missing = [];
  for (const page of manual)
    for (const p of missingPaths(read(page), dirname(page))) missing.push(`${page}: ${p}`);
  for (const file of sources) {
    const comments = read(file)
      .split('\n')
      .filter((l) => (file.endsWith('CMakeLists.txt') ? /^\s*#/ : /^\s*\/\//).test(l))
      .join('\n');
    for (const p of missingPaths(comments, dirname(file))) missing.push(`${file}: ${p}`);
  }
  assert.deepEqual(missing, []);
});

test('no code comment or page cites a document outside the repository', () => {
  const outside = [];
  for (const file of [...sources.filter((f) => f !== 'tests/docs/docs.test.mjs'), ...manual]) {
    read(file)
      .split('\n')
      .forEach((line, i) => {
        if (/\bspec §|reference-spec|ARCHITECTURE\.md|shared\/(design|paper)/.test(line))
          outside.push(`${file}:${i + 1}`);
      });
  }
  assert.deepEqual(outside, []);
});

test('every lakewatch command shown is a subcommand and every flag is in its --help', () => {
  const helps = new Map();
  const help = (sub) => {
    if (!helps.has(sub)) {
      let out = '';
      try {
        out = execFileSync(binary, [...sub.split(' '), '--help'], {
          encoding: 'utf8',
          stdio: ['ignore', 'pipe', 'pipe'],
        });
      } catch (e) {
        out = `${e.stdout || ''}${e.stderr || ''}`;
        if (e.status !== 0) out = null;
      }
      helps.set(sub, out);
    }
    return helps.get(sub);
  };
  const wrong = [];
  let checked = 0;
  for (const page of manual) {
    const blocks = [...read(page).matchAll(/```(?:sh|bash)?\n([\s\S]*?)```/g)].map((m) =>
      m[1].replace(/\\\n\s*/g, ' '),
    );
    const inline = [...read(page).matchAll(/`((?:build\/)?lakewatch [^`]+)`/g)].map((m) => m[1]);
    for (const text of [...blocks, ...inline]) {
      for (const [, command, rest] of text.matchAll(
        /(?:^|[\s(;&|])(?:build\/|\$BUILD\/|\.\/)?lakewatch ([a-z][a-z-]*)([^\n#|;&]*)/g,
      )) {
        // A command with subcommands of its own (`jobs <task|manifest>`) takes the next word.
        const next = rest.trim().split(/\s+/)[0];
        const nested = help(command) !== null && new RegExp(`<[^>]*\\b${next}\\b[^>]*>`).test(help(command));
        const sub = nested ? `${command} ${next}` : command;
        const usage = help(sub);
        if (usage === null) {
          wrong.push(`${page}: lakewatch ${sub} is not a subcommand`);
          continue;
        }
        for (const [, flag] of rest.matchAll(/(?:^|\s)(--[a-z][a-z0-9-]*)/g)) {
          if (flag === '--help') continue;
          checked++;
          if (!new RegExp(`${flag}(?![a-z0-9-])`).test(usage))
            wrong.push(`${page}: lakewatch ${sub} ${flag} is not in its --help`);
        }
      }
    }
  }
  assert.ok(checked > 50, `only ${checked} flags found: the pattern no longer matches the pages`);
  assert.deepEqual(wrong, []);
});
