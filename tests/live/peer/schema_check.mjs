// The subset of JSON Schema the project's channels use (type, properties, required, items), for the
// tests that check live payloads against their advertised schema (client.mjs, stack_client.mjs).
// The subset of JSON Schema the channels use: type (one or a list), properties, required, items.
export function isType(type, value) {
  switch (type) {
    case "object": return typeof value === "object" && value !== null && !Array.isArray(value);
    case "array": return Array.isArray(value);
    case "number": return typeof value === "number" && Number.isFinite(value);
    case "integer": return Number.isInteger(value);
    case "string": return typeof value === "string";
    case "boolean": return typeof value === "boolean";
    case "null": return value === null;
    default: throw new Error(`schema type ${type} is not in the checked subset`);
  }
}
export function checkSchema(schema, value, path, errors) {
  if (schema.type !== undefined) {
    const types = [].concat(schema.type);
    if (!types.some((t) => isType(t, value))) {
      errors.push(`${path}: expected ${types.join("|")}, got ${JSON.stringify(value)}`);
      return;
    }
  }
  if (isType("object", value)) {
    for (const name of schema.required ?? []) if (!(name in value)) errors.push(`${path}.${name}: required, missing`);
    for (const [name, sub] of Object.entries(schema.properties ?? {}))
      if (name in value) checkSchema(sub, value[name], `${path}.${name}`, errors);
  }
  if (Array.isArray(value) && schema.items) value.forEach((v, i) => checkSchema(schema.items, v, `${path}[${i}]`, errors));
}
// The checker itself must refuse what it should (else every payload would "pass").
{
  const schema = { type: "object", properties: { a: { type: "integer" }, b: { type: "array", items: { type: ["string", "null"] } } }, required: ["a"] };
  const errs = (v) => { const e = []; checkSchema(schema, v, "$", e); return e.length; };
  if (errs({ a: 1, b: ["x", null] }) !== 0 || errs({ b: [] }) !== 1 || errs({ a: 1.5 }) !== 1 || errs({ a: 1, b: [3] }) !== 1 || errs([]) !== 1)
    throw new Error("the schema checker is broken");
}
