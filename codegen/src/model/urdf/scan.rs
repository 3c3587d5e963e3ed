//! A cheap pre-scan of a URDF's raw text that bounds it before any parser sees it.
//!
//! `urdf-rs` and roxmltree build trees recursively or in memory proportional to the input, so a
//! hostile document (20 000 nested elements, 100 MB, an entity that expands a billion times)
//! overflows the stack or runs for minutes. The scan is one forward pass over the bytes with a
//! depth counter and no recursion: linear time, constant memory. It understands just enough XML
//! to count correctly: comments, CDATA sections, processing instructions and quoted attribute
//! values (which may contain `>`) are skipped as units. A malformed document that passes is left
//! to the parsers, which report it.

/// The largest URDF document read, in bytes (16 MiB; the UR5 is 4.5 kB, a 12-joint arm with
/// meshes named and every tag written about 20 kB).
pub const MAX_URDF_BYTES: usize = 16 << 20;
/// The deepest element nesting accepted (a URDF needs 4: robot, link, inertial, origin).
pub const MAX_XML_DEPTH: usize = 64;
/// The most XML nodes (elements, comments, processing instructions, CDATA sections) accepted.
pub const MAX_XML_NODES: usize = 200_000;
/// The most attributes on one element (`<inertia>` has six).
pub const MAX_XML_ATTRIBUTES: usize = 64;

/// A limit the document breaks: what, how much was found, the limit, where and how to fix it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Exceeded {
    pub what: &'static str,
    pub found: usize,
    pub limit: usize,
    /// Byte offset where the limit was first exceeded (for a line and column).
    pub offset: Option<usize>,
    pub fix: &'static str,
}

const DTD_FIX: &str = "remove the <!DOCTYPE> (and any <!ENTITY>): a robot description needs no DTD, and entity \
                       definitions are how a small file expands to gigabytes";

/// Checks every limit; the first one broken, in the order size, DTD, depth, nodes, attributes.
pub(crate) fn scan(text: &str) -> Result<(), Exceeded> {
    check_size(text.len())?;
    let stats = Stats::of(text.as_bytes())?;
    let limits = [
        Exceeded {
            what: "element nesting depth",
            found: stats.depth,
            limit: MAX_XML_DEPTH,
            offset: stats.depth_at,
            fix: "a URDF nests at most a few elements (robot > link > inertial > origin); this document is not a robot description",
        },
        Exceeded {
            what: "number of XML nodes (elements, comments, processing instructions, CDATA)",
            found: stats.nodes,
            limit: MAX_XML_NODES,
            offset: stats.nodes_at,
            fix: "a serial arm needs a few dozen elements per joint; split the file or remove what is not the robot",
        },
        Exceeded {
            what: "attributes on one element",
            found: stats.attributes,
            limit: MAX_XML_ATTRIBUTES,
            offset: stats.attributes_at,
            fix: "URDF elements have at most six attributes (<inertia>); remove the others",
        },
    ];
    // The first limit broken, in that order.
    match limits.into_iter().find(|e| e.found > e.limit) {
        Some(exceeded) => Err(exceeded),
        None => Ok(()),
    }
}

/// The size limit alone, so that a file can be refused before it is read whole.
pub(crate) fn check_size(bytes: usize) -> Result<(), Exceeded> {
    if bytes > MAX_URDF_BYTES {
        return Err(Exceeded {
            what: "document size in bytes",
            found: bytes,
            limit: MAX_URDF_BYTES,
            offset: None,
            fix: "a robot description is kilobytes: keep meshes in their own files (<mesh filename=...>) instead of inline",
        });
    }
    Ok(())
}

/// What one pass counts: the deepest nesting, the node count, the widest element, and where.
#[derive(Debug, Default, PartialEq, Eq)]
struct Stats {
    depth: usize,
    depth_at: Option<usize>,
    nodes: usize,
    nodes_at: Option<usize>,
    attributes: usize,
    attributes_at: Option<usize>,
}

impl Stats {
    /// One pass; an error only for a DTD (found at once: nothing after it needs reading).
    fn of(bytes: &[u8]) -> Result<Stats, Exceeded> {
        let mut s = Stats::default();
        let mut depth = 0usize;
        let mut i = 0;
        while let Some(lt) = find(bytes, i, b"<") {
            let rest = &bytes[lt + 1..];
            if !rest.starts_with(b"/") {
                s.count_node(lt);
            }
            i = if rest.starts_with(b"!--") {
                end_of(bytes, lt + 4, b"-->")
            } else if rest.starts_with(b"![CDATA[") {
                end_of(bytes, lt + 9, b"]]>")
            } else if rest.starts_with(b"!") {
                // <!DOCTYPE, <!ENTITY, <!ELEMENT, ...: every other declaration is part of a DTD.
                return Err(Exceeded {
                    what: "DTD declarations (<!DOCTYPE, <!ENTITY)",
                    found: 1,
                    limit: 0,
                    offset: Some(lt),
                    fix: DTD_FIX,
                });
            } else if rest.starts_with(b"?") {
                end_of(bytes, lt + 2, b"?>")
            } else if rest.starts_with(b"/") {
                depth = depth.saturating_sub(1);
                end_of(bytes, lt + 2, b">")
            } else {
                let tag = Tag::read(bytes, lt + 1);
                if tag.attributes > s.attributes {
                    (s.attributes, s.attributes_at) = (tag.attributes, Some(lt));
                }
                // An empty element `<a/>` is as deep as any other, but does not stay open.
                if depth + 1 > s.depth {
                    (s.depth, s.depth_at) = (depth + 1, Some(lt));
                }
                if !tag.empty {
                    depth += 1;
                }
                tag.end
            };
        }
        Ok(s)
    }

    fn count_node(&mut self, at: usize) {
        self.nodes += 1;
        if self.nodes == MAX_XML_NODES + 1 {
            self.nodes_at = Some(at);
        }
    }
}

/// A start tag: where it ends, how many attributes it has, and whether it is `<.../>`.
struct Tag {
    end: usize,
    attributes: usize,
    empty: bool,
}

impl Tag {
    /// Reads from just after `<` to just after the closing `>` (or the end of the text), skipping
    /// quoted values, in which `>` and `=` are text.
    fn read(bytes: &[u8], start: usize) -> Tag {
        let mut attributes = 0;
        let mut previous = 0u8;
        let mut i = start;
        while i < bytes.len() {
            match bytes[i] {
                quote @ (b'"' | b'\'') => {
                    i = find(bytes, i + 1, &[quote]).map_or(bytes.len(), |q| q + 1);
                    previous = quote;
                    continue;
                }
                b'=' => attributes += 1,
                b'>' => return Tag { end: i + 1, attributes, empty: previous == b'/' },
                b if b.is_ascii_whitespace() => {
                    i += 1;
                    continue;
                }
                _ => {}
            }
            previous = bytes[i];
            i += 1;
        }
        Tag { end: bytes.len(), attributes, empty: false }
    }
}

/// Just after the first `pattern` at or after `from`; the end of the text if there is none.
fn end_of(bytes: &[u8], from: usize, pattern: &[u8]) -> usize {
    find(bytes, from, pattern).map_or(bytes.len(), |at| at + pattern.len())
}

/// The first `pattern` at or after `from`.
fn find(bytes: &[u8], from: usize, pattern: &[u8]) -> Option<usize> {
    let hay = bytes.get(from..)?;
    let first = *pattern.first()?;
    let mut at = 0;
    // Jump from one candidate first byte to the next: linear for the short patterns used here.
    while let Some(k) = hay[at..].iter().position(|&b| b == first) {
        let start = at + k;
        if hay[start..].starts_with(pattern) {
            return Some(from + start);
        }
        at = start + 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(text: &str) -> Stats {
        Stats::of(text.as_bytes()).unwrap()
    }

    fn nested(n: usize) -> String {
        format!("{}{}", "<a>".repeat(n), "</a>".repeat(n))
    }

    #[test]
    fn counts_depth_nodes_and_attributes() {
        let s = stats("<?xml version=\"1.0\"?><robot name=\"r\"><link name=\"a\"><inertial/></link><x a='1' b=\"2\" c = '3'/></robot>");
        assert_eq!((s.depth, s.nodes, s.attributes), (3, 5, 3));
    }

    #[test]
    fn self_closing_tags_do_not_nest() {
        assert_eq!(stats(&"<a/>".repeat(1000)).depth, 1);
        assert_eq!(stats("<a x=\"1\"/><b />").depth, 1);
        // A `/` inside a quoted value does not make the tag empty.
        assert_eq!(stats("<a x=\"1/\"><b x='/'></b></a>").depth, 2);
    }

    #[test]
    fn quoted_values_may_hold_markup() {
        let s = stats("<a x=\"1 > 0 <b>\" y='<!DOCTYPE = >'><c/></a>");
        assert_eq!((s.depth, s.nodes, s.attributes), (2, 2, 2));
    }

    #[test]
    fn comments_cdata_and_instructions_are_skipped_whole() {
        let s = stats("<!-- <a><a><a> <!DOCTYPE x> --><r><![CDATA[<a><a> ]] > ]]><?pi <a><a> ?></r>");
        assert_eq!((s.depth, s.nodes), (1, 4));
        assert_eq!(stats("<r><!----></r>").depth, 1);
    }

    #[test]
    fn depth_is_found_without_recursion() {
        assert_eq!(stats(&nested(MAX_XML_DEPTH)).depth, MAX_XML_DEPTH);
        let deep = nested(1_000_000);
        let e = scan(&deep).unwrap_err();
        assert_eq!((e.what, e.found, e.limit, e.offset), ("element nesting depth", 1_000_000, MAX_XML_DEPTH, Some(3 * 999_999)));
        assert!(scan(&nested(MAX_XML_DEPTH)).is_ok());
        assert_eq!(scan(&nested(MAX_XML_DEPTH + 1)).unwrap_err().found, MAX_XML_DEPTH + 1);
    }

    #[test]
    fn every_dtd_declaration_is_refused() {
        for doc in ["<!DOCTYPE r><r/>", "<?xml version='1.0'?>\n<!DOCTYPE r [<!ENTITY a 'aaaa'>]><r>&a;</r>", "<r><!ENTITY a 'b'></r>"] {
            let e = scan(doc).unwrap_err();
            assert_eq!((e.found, e.limit), (1, 0), "{doc}");
            assert!(e.fix.contains("DOCTYPE"));
        }
    }

    #[test]
    fn node_and_attribute_limits() {
        let wide = "<r/>".repeat(MAX_XML_NODES);
        assert!(scan(&wide).is_ok());
        let e = scan(&format!("{wide}<r/>")).unwrap_err();
        assert_eq!((e.found, e.limit, e.offset), (MAX_XML_NODES + 1, MAX_XML_NODES, Some(4 * MAX_XML_NODES)));
        let attrs = |n: usize| format!("<r {}/>", (0..n).map(|k| format!("a{k}=\"{k}\"")).collect::<Vec<_>>().join(" "));
        assert!(scan(&attrs(MAX_XML_ATTRIBUTES)).is_ok());
        assert_eq!(scan(&attrs(MAX_XML_ATTRIBUTES + 1)).unwrap_err().found, MAX_XML_ATTRIBUTES + 1);
    }

    #[test]
    fn size_limit() {
        assert!(check_size(MAX_URDF_BYTES).is_ok());
        assert_eq!(check_size(MAX_URDF_BYTES + 1).unwrap_err().found, MAX_URDF_BYTES + 1);
    }

    #[test]
    fn truncated_and_odd_input_never_panics() {
        for doc in [
            "<",
            "<!",
            "<!-",
            "<!--",
            "<![CDATA[",
            "<?",
            "</",
            "<a",
            "<a x='",
            "<a x=\"1",
            "</a></a></a>",
            "<a/",
            "<<<>>>",
            "\u{e9}<\u{e9}/>",
        ] {
            let _ = scan(doc);
        }
        assert_eq!(stats("</a></a><b>").depth, 1);
    }
}
