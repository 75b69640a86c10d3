//! Shared by the fuzz targets.

/// libfuzzer-sys aborts on any panic, even one rayme catches and reports as an error (a
/// third-party parser bug on hostile input). Keep its hook for every other panic.
pub fn quiet_caught_parser_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let fuzzer_hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !rayme::load::is_catching_parser_panic() {
                fuzzer_hook(info);
            }
        }));
    });
}
