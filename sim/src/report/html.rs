//! The page's HTML: the template with the styles, the data, three.js and the viewer filled in.

use super::model::PageData;

const TEMPLATE: &str = include_str!("../../assets/viewer/page.html");
const STYLE: &str = include_str!("../../assets/viewer/viewer.css");
const VIEWER: &str = include_str!("../../assets/viewer/viewer.js");
const THREE: &str = include_str!("../../assets/viewer/three.module.min.js");
const THREE_LICENSE: &str = include_str!("../../assets/viewer/three-LICENSE.txt");

/// The page for `data`.
pub(super) fn render(data: &PageData) -> Result<String, serde_json::Error> {
    let json = script_json(&serde_json::to_string(data)?);
    // The library travels as a JSON string: no text inside it can end the script element.
    let three = script_json(&serde_json::to_string(THREE)?);
    let title = escape(&data.title);
    Ok(fill(
        TEMPLATE,
        &[("TITLE", &title), ("STYLE", STYLE), ("DATA", &json), ("THREE_LICENSE", THREE_LICENSE), ("THREE", &three), ("VIEWER", VIEWER)],
    ))
}

/// Replaces each `{{NAME}}` in `template` in one pass, so that a value that happens to contain
/// a marker is never filled in again. An unknown marker is kept as it is.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(template.len() + values.iter().map(|(_, v)| v.len()).sum::<usize>());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        let (before, marker) = rest.split_at(start);
        out.push_str(before);
        let name = marker[2..].find("}}").map(|end| &marker[2..2 + end]);
        match name.and_then(|n| values.iter().find(|(k, _)| *k == n)) {
            Some((name, value)) => {
                out.push_str(value);
                rest = &marker[name.len() + 4..];
            }
            None => {
                out.push_str("{{");
                rest = &marker[2..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// JSON that is safe inside a `<script>` element: `<` only occurs inside strings, where
/// `\u003c` means the same.
fn script_json(json: &str) -> String {
    json.replace('<', "\\u003c")
}

/// Text for HTML content.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Standard base64 with padding (RFC 4648), for the plots' `data:` URLs.
pub(super) fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], chunk.get(1).copied().unwrap_or(0), chunk.get(2).copied().unwrap_or(0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            let c = if i <= chunk.len() { ALPHABET[(n >> shift) as usize & 63] } else { b'=' };
            out.push(c as char);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648() {
        let cases = [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("foobar", "Zm9vYmFy")];
        for (text, encoded) in cases {
            assert_eq!(base64(text.as_bytes()), encoded);
        }
    }

    #[test]
    fn markers_are_filled_once_and_unknown_ones_kept() {
        let out = fill("a{{X}}b{{Y}}c{{Z}}{{", &[("X", "{{Y}}"), ("Y", "2")]);
        assert_eq!(out, "a{{Y}}b2c{{Z}}{{");
    }

    #[test]
    fn embedded_json_cannot_close_the_script() {
        assert_eq!(script_json(r#"{"t":"</script>"}"#), r#"{"t":"\u003c/script>"}"#);
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
