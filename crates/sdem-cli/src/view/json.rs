//! The little JSON the HTML page embeds: string literals safe inside a `<script>`
//! element, and numbers that read back to the same `f64`.

/// A JSON string literal; `<`, `>` and `&` are written as `\u` escapes so the text
/// can sit inside an HTML `<script>` element whatever the names in the robot are.
pub fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '<' | '>' | '&' | '\u{2028}' | '\u{2029}' => {
                out.push_str(&format!("\\u{:04x}", c as u32));
            }
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A JSON number that parses back to exactly `x` (shortest round-trip form);
/// `null` for a value that is not finite.
pub fn number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".to_string()
    }
}

/// A JSON array of numbers.
pub fn numbers(xs: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = xs.into_iter().map(number).collect();
    format!("[{}]", items.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_cannot_close_the_script_element() {
        assert_eq!(string("a\"b"), "\"a\\\"b\"");
        assert_eq!(string("</script>"), "\"\\u003c/script\\u003e\"");
        assert_eq!(string("x\ny"), "\"x\\u000ay\"");
    }

    #[test]
    fn numbers_round_trip() {
        for x in [0.1, -1.5e-300, 1e21, 0.0, 4.642575810304916] {
            assert_eq!(number(x).parse::<f64>().unwrap(), x);
        }
        assert_eq!(number(f64::NAN), "null");
        assert_eq!(numbers([1.0, 2.5]), "[1.0,2.5]");
    }
}
