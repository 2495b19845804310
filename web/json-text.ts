// Whitespace-only rewriting of JSON text. Both functions keep every token (strings, numbers,
// literals) exactly as written, so no value is re-rounded: a 64-bit seed such as
// 18446744073709551615 or a number written as 1.9e6 survives byte for byte, which
// JSON.parse → JSON.stringify would not guarantee.

/** Removes all whitespace outside strings. The input is assumed to be JSON. */
export function minifyJson(text: string): string {
  let out = '';
  let inString = false;
  for (let i = 0; i < text.length; i += 1) {
    const ch = text[i]!;
    if (inString) {
      out += ch;
      if (ch === '\\') {
        i += 1;
        out += text[i] ?? '';
      } else if (ch === '"') inString = false;
    } else if (ch === '"') {
      inString = true;
      out += ch;
    } else if (ch !== ' ' && ch !== '\n' && ch !== '\r' && ch !== '\t') {
      out += ch;
    }
  }
  return out;
}

/**
 * Indents JSON text by two spaces per level, laid out exactly as `JSON.stringify(value, null, 2)`
 * lays out the same value (empty `{}` and `[]` stay on one line, `"key": value`).
 */
export function prettyJson(text: string): string {
  const compact = minifyJson(text);
  let out = '';
  let depth = 0;
  let inString = false;
  const newline = () => '\n' + '  '.repeat(depth);
  for (let i = 0; i < compact.length; i += 1) {
    const ch = compact[i]!;
    if (inString) {
      out += ch;
      if (ch === '\\') {
        i += 1;
        out += compact[i] ?? '';
      } else if (ch === '"') inString = false;
      continue;
    }
    switch (ch) {
      case '"':
        inString = true;
        out += ch;
        break;
      case '{':
      case '[': {
        const close = ch === '{' ? '}' : ']';
        if (compact[i + 1] === close) {
          out += ch + close;
          i += 1;
        } else {
          depth += 1;
          out += ch + newline();
        }
        break;
      }
      case '}':
      case ']':
        depth -= 1;
        out += newline() + ch;
        break;
      case ',':
        out += ',' + newline();
        break;
      case ':':
        out += ': ';
        break;
      default:
        out += ch;
    }
  }
  return out;
}
