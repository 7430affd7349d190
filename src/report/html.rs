//! The few pieces of HTML the report is made of: escaped text, tables, embedded files as data
//! URIs. No script, no external resource: the page opens from disk anywhere.

use base64::Engine;

/// `text` with `&`, `<`, `>` and `"` escaped, for element content and attribute values.
pub(super) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// A `data:` URI of `bytes` with media type `mime`.
pub(super) fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// A table: `header` cells, then `rows` (cell text escaped here).
pub(super) fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = String::from("<table>\n<thead><tr>");
    for h in header {
        out.push_str(&format!("<th>{}</th>", escape(h)));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for r in rows {
        out.push_str("<tr>");
        for c in r {
            out.push_str(&format!("<td>{}</td>", escape(c)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

/// The page around `body`, with its style sheet inline.
pub(super) fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        escape(title)
    )
}

const STYLE: &str = "body { font-family: sans-serif; margin: 2em auto; padding: 0 1em; max-width: 1250px; color: #222; }
h1 { border-bottom: 2px solid #444; }
h2 { margin-top: 2em; border-bottom: 1px solid #aaa; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; font-variant-numeric: tabular-nums; }
th { background: #eee; }
img, video { max-width: 100%; border: 1px solid #ccc; }
.episodes { display: flex; flex-wrap: wrap; gap: 1em; }
.episode { flex: 1 1 600px; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; }
.note { color: #666; }
";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_files_become_data_uris() {
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        assert_eq!(data_uri("image/png", b"hi"), "data:image/png;base64,aGk=");
        let t = table(&["x"], &[vec!["<1>".into()]]);
        assert!(t.contains("<td>&lt;1&gt;</td>") && t.contains("<th>x</th>"));
    }
}
