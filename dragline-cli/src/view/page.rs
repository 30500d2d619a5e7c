//! The viewer as HTML: a whole page (`view`), or a block inside another page (`report`). The
//! script and style are in the binary (`include_str!`) and the run's data is inline, so the
//! page opens offline, from a file, with no request.

const SCRIPT: &str = include_str!("viewer.js");
const STYLE: &str = include_str!("viewer.css");

/// JSON made safe inside `<script type="application/json">`: every `<` escaped, so no text of
/// the model (a name, a message) can end the script element. `<` occurs only inside strings.
pub fn script_json(data: &serde_json::Value) -> String {
    serde_json::to_string(data).unwrap_or_default().replace('<', "\\u003c")
}

/// The viewer's block: its style, its element, its data and its script.
pub fn block(data: &serde_json::Value) -> String {
    format!(
        "<style>\n{STYLE}</style>\n<div id=\"dragline-viewer\"><noscript>The interactive viewer needs JavaScript.</noscript></div>\n<script type=\"application/json\" id=\"dragline-data\">{}</script>\n<script>\n{SCRIPT}</script>\n",
        script_json(data)
    )
}

/// A whole page holding the viewer.
pub fn document(title: &str, data: &serde_json::Value) -> String {
    format!(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>body{{margin:0.5em 1em}}</style>\n</head><body>\n{}</body></html>\n",
        html(title),
        block(data)
    )
}

/// Text as HTML (`&`, `<`, `>` escaped).
pub fn html(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_text_cannot_end_the_script() {
        let data = serde_json::json!({"name": "a</script><script>alert(1)</script>", "x": [1.5]});
        let page = document("t </title>", &data);
        assert_eq!(page.matches("</script>").count(), 2, "only the page's own two scripts end");
        assert!(page.contains("<title>t &lt;/title&gt;</title>"));
        // and the JSON reads back as it was
        let start = page.find("id=\"dragline-data\">").unwrap() + "id=\"dragline-data\">".len();
        let end = start + page[start..].find("</script>").unwrap();
        let back: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
        assert_eq!(back, data);
    }

    #[test]
    fn the_page_makes_no_request() {
        let page = document("x", &serde_json::json!({}));
        for needle in ["src=", "href=", "http:", "https:", "@import", "url(", "fetch(", "XMLHttpRequest"] {
            assert!(!page.contains(needle), "the page holds `{needle}`");
        }
    }
}
