//! The Foxglove SDK's log (`tracing`): warnings and errors go to stderr, and the SDK's note that
//! a client's outbox is full (it then drops that client's oldest messages) becomes a
//! [`EventKind::ClientSlow`] link event. The SDK throttles that note to one per 30 s.

use std::fmt::Write as _;
use std::io::Write as _;
use std::sync::Mutex;

use tracing::field::{Field, Visit};
use tracing::span::{Attributes, Id, Record};
use tracing::{Event, Level, Metadata, Subscriber};

use crate::live::EventSender;
use crate::messages::EventKind;

/// A minimal `tracing` subscriber for the SDK's events.
pub struct SdkLog {
    tx: Mutex<EventSender>,
    verbose: bool,
}

impl SdkLog {
    /// Sends slow-client notes to `tx`; `verbose` also prints the SDK's info messages.
    pub fn new(tx: EventSender, verbose: bool) -> Self {
        Self {
            tx: Mutex::new(tx),
            verbose,
        }
    }
}

/// Collects an event's fields as text.
struct Text(String);

impl Visit for Text {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        if !self.0.is_empty() {
            self.0.push(' ');
        }
        if field.name() == "message" {
            let _ = write!(self.0, "{value:?}");
        } else {
            let _ = write!(self.0, "{}={value:?}", field.name());
        }
    }
}

impl Subscriber for SdkLog {
    fn enabled(&self, m: &Metadata<'_>) -> bool {
        m.is_event()
            && *m.level()
                <= if self.verbose {
                    Level::DEBUG
                } else {
                    Level::INFO
                }
    }
    fn new_span(&self, _: &Attributes<'_>) -> Id {
        Id::from_u64(1)
    }
    fn record(&self, _: &Id, _: &Record<'_>) {}
    fn record_follows_from(&self, _: &Id, _: &Id) {}
    fn event(&self, e: &Event<'_>) {
        let mut text = Text(String::new());
        e.record(&mut text);
        let level = *e.metadata().level();
        if text.0.contains("outbox for client") && text.0.contains("full") {
            if let Ok(tx) = self.tx.lock() {
                let _ = tx.send((
                    EventKind::ClientSlow,
                    format!(
                        "{}: the client cannot keep up, its oldest queued messages are dropped",
                        text.0
                    ),
                ));
            }
        } else if level <= Level::WARN || self.verbose {
            let _ = writeln!(
                std::io::stderr(),
                "soleguard-live: foxglove {level}: {}",
                text.0
            );
        }
    }
    fn enter(&self, _: &Id) {}
    fn exit(&self, _: &Id) {}
}
