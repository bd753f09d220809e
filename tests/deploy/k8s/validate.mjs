// Renders a kustomize overlay and validates every object it yields against the Kubernetes
// OpenAPI schemas carried by the kubernetes-models package (offline: no API server).
//
//   node validate.mjs render DIR          # kubectl kustomize DIR; one line per object
//   node validate.mjs json DIR            # the same, then the objects as a JSON array
//   node validate.mjs invalid FILE WHERE  # FILE's objects must each FAIL, naming WHERE
//
// Exit 0 when every check holds, 1 otherwise (each failure on stderr). An object whose
// apiVersion/kind has no model is a failure, not a pass.
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { parseAllDocuments } from "yaml";

// The model class of an object: kubernetes-models/<apiVersion> exports one class per kind.
async function modelOf(object) {
  const { apiVersion, kind } = object ?? {};
  if (typeof apiVersion !== "string" || typeof kind !== "string") {
    throw new Error("an object without apiVersion and kind");
  }
  let module;
  try {
    module = await import(`kubernetes-models/${apiVersion}`);
  } catch {
    throw new Error(`no model for apiVersion ${apiVersion}`);
  }
  if (typeof module[kind] !== "function") throw new Error(`no model for ${apiVersion} ${kind}`);
  return module[kind];
}

function parse(text, source) {
  const docs = parseAllDocuments(text);
  const objects = [];
  for (const doc of docs) {
    if (doc.errors.length > 0) throw new Error(`${source}: ${doc.errors[0].message}`);
    const object = doc.toJS();
    if (object !== null) objects.push(object);
  }
  if (objects.length === 0) throw new Error(`${source}: no objects`);
  return objects;
}

const label = (o) => `${o.kind} ${o.metadata?.namespace ?? "-"}/${o.metadata?.name}`;

// The error of validating `object` with its model, or null when it is valid.
async function validationError(object) {
  try {
    const Model = await modelOf(object);
    new Model(object).validate();
    return null;
  } catch (e) {
    return e.message;
  }
}

async function validateAll(objects, log) {
  let failures = 0;
  for (const object of objects) {
    const error = await validationError(object);
    if (error === null) {
      log(`ok ${label(object)}`);
    } else {
      console.error(`invalid ${label(object)}: ${error}`);
      ++failures;
    }
  }
  return failures;
}

function render(dir) {
  return execFileSync("kubectl", ["kustomize", dir], { encoding: "utf8", maxBuffer: 64 << 20 });
}

async function main([mode, target, where]) {
  if (mode === "render" || mode === "json") {
    const objects = parse(render(target), target);
    const log = mode === "render" ? (line) => console.log(line) : (line) => console.error(line);
    const failures = await validateAll(objects, log);
    if (failures > 0) return 1;
    if (mode === "json") console.log(JSON.stringify(objects));
    else console.log(`${target}: ${objects.length} objects valid`);
    return 0;
  }
  if (mode === "invalid" && where) {
    let missed = 0;
    for (const object of parse(readFileSync(target, "utf8"), target)) {
      const error = await validationError(object);
      if (error === null || !error.includes(where)) {
        console.error(`${label(object)}: expected a failure at ${where}, got ${error ?? "valid"}`);
        ++missed;
      } else {
        console.log(`rejected as expected ${label(object)}: ${error}`);
      }
    }
    return missed > 0 ? 1 : 0;
  }
  console.error("usage: node validate.mjs render|json DIR | invalid FILE WHERE");
  return 2;
}

main(process.argv.slice(2)).then(
  (code) => process.exit(code),
  (e) => {
    console.error(e.message);
    process.exit(1);
  },
);
