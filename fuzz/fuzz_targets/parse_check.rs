//! bytes -> `parser::decode` -> `compile`. Must never panic; every diagnostic (error or
//! warning) must have a span inside the source, and must render.
#![no_main]

use dragline_lang::syntax::diag::Diagnostic;
use libfuzzer_sys::fuzz_target;

fn check_span(d: &Diagnostic, len: usize, what: &str) {
    assert!(
        d.span.start <= d.span.end && d.span.end <= len,
        "{what} span {:?} outside the source (length {len}): {}",
        d.span,
        d.message
    );
}

fuzz_target!(|data: &[u8]| {
    let src = match dragline_lang::syntax::parser::decode(data) {
        Ok(src) => src,
        Err(d) => {
            check_span(&d, data.len(), "decode error");
            assert!(d.span.start < d.span.end, "empty span for invalid UTF-8: {:?}", d.span);
            let shown = String::from_utf8_lossy(data);
            let _ = d.render("fuzz.loop", &shown);
            return;
        }
    };
    match dragline_lang::compile(src) {
        Ok(compiled) => {
            for d in &compiled.warnings {
                check_span(d, src.len(), "warning");
                let _ = d.render("fuzz.loop", src);
            }
        }
        Err(diags) => {
            assert!(
                dragline_lang::syntax::diag::has_errors(&diags),
                "compile failed with no error diagnostic: {diags:?}"
            );
            for d in &diags {
                check_span(d, src.len(), "error");
                let _ = d.render("fuzz.loop", src);
            }
        }
    }
});
