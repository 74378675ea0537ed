#!/usr/bin/env node
// Runs the Khronos glTF-Validator (npm `gltf-validator`) on each file named.
//
//   node tools/validator/validate.mjs FILE.glb FILE.gltf ...
//
// For each file it prints the numbers of errors, warnings, infos and hints,
// then every message (errors and warnings always; infos and hints too, marked
// as such, since they often point at a real slip). A `.gltf` file's external
// resources (its `.bin`, images) are read from beside it.
// Exit status: 0 when no file has an error or a warning, 1 otherwise, 2 on a
// usage error or a file that could not be read or recognised.

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { validateBytes, version } from 'gltf-validator';

const SEVERITY = ['error', 'warning', 'info', 'hint'];

async function validateFile(file) {
  const full = path.resolve(file);
  const bytes = new Uint8Array(await readFile(full));
  const report = await validateBytes(bytes, {
    uri: path.basename(full),
    maxIssues: 0, // no limit
    externalResourceFunction: async (uri) => {
      const resource = path.resolve(path.dirname(full), decodeURIComponent(uri));
      return new Uint8Array(await readFile(resource));
    },
  });
  return report;
}

async function main(files) {
  if (files.length === 0) {
    console.error('usage: node tools/validator/validate.mjs FILE...');
    return 2;
  }
  let status = 0;
  for (const file of files) {
    let report;
    try {
      report = await validateFile(file);
    } catch (e) {
      console.log(`${file}: FAILED to validate: ${e && e.message ? e.message : e}`);
      status = 2;
      continue;
    }
    const issues = report.issues;
    console.log(
      `${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
        `${issues.numInfos} infos, ${issues.numHints} hints` +
        (issues.truncated ? ' (truncated)' : '') +
        ` [gltf-validator ${version()}]`,
    );
    const messages = [...issues.messages].sort((a, b) => a.severity - b.severity);
    for (const m of messages) {
      const severity = SEVERITY[m.severity] ?? `severity ${m.severity}`;
      const where = m.pointer ? ` at ${m.pointer}` : m.offset !== undefined ? ` at byte ${m.offset}` : '';
      console.log(`  ${severity}: ${m.code}${where}: ${m.message}`);
    }
    if ((issues.numErrors > 0 || issues.numWarnings > 0) && status === 0) {
      status = 1;
    }
  }
  return status;
}

process.exitCode = await main(process.argv.slice(2));
