//! The Foxglove layout shipped in the repository (`tools/live/foxglove-layout.json`) shows only
//! topics `soleguard-live` serves and fields their schemas have, and every panel in its layout
//! tree is configured.

use serde_json::Value;
use soleguard_live::messages::{
    LINK_EVENTS_TOPIC, LINK_TOPIC, SCENE_TOPIC, STATUS_TOPIC, TRANSITIONS_TOPIC, link_schema,
    status_schema, transition_schema,
};

fn strings<'a>(v: &'a Value, key: &str, out: &mut Vec<&'a str>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                if k == key
                    && let Some(s) = x.as_str()
                {
                    out.push(s);
                }
                strings(x, key, out);
            }
        }
        Value::Array(a) => a.iter().for_each(|x| strings(x, key, out)),
        _ => {}
    }
}

fn leaves<'a>(v: &'a Value, out: &mut Vec<&'a str>) {
    match v {
        Value::String(s) => out.push(s),
        Value::Object(m) => {
            for k in ["first", "second"] {
                if let Some(x) = m.get(k) {
                    leaves(x, out);
                }
            }
        }
        _ => {}
    }
}

#[test]
fn layout_names_only_served_topics_and_fields() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/foxglove-layout.json"))
            .unwrap();
    let layout: Value = serde_json::from_str(&text).unwrap();
    let schemas = [
        (STATUS_TOPIC, status_schema()),
        (TRANSITIONS_TOPIC, transition_schema()),
        (LINK_TOPIC, link_schema()),
    ];
    let mut paths = Vec::new();
    strings(&layout["configById"], "value", &mut paths);
    strings(&layout["configById"], "topicPath", &mut paths);
    let mut checked = 0;
    for p in paths {
        if p.parse::<f64>().is_ok() {
            continue; // a reference line
        }
        let (topic, field) = p.split_once('.').unwrap_or((p, ""));
        let Some((_, schema)) = schemas.iter().find(|(t, _)| *t == topic) else {
            panic!("{p}: topic not served");
        };
        if !field.is_empty() {
            assert!(
                schema["properties"].get(field).is_some(),
                "{p}: no field {field} in the schema"
            );
        }
        checked += 1;
    }
    assert!(checked >= 8, "{checked} paths checked");
    let mut topics = Vec::new();
    strings(&layout["configById"], "topicToRender", &mut topics);
    assert_eq!(topics, [LINK_EVENTS_TOPIC]);
    let scene = &layout["configById"]["3D!soleguard-sole"]["topics"];
    assert_eq!(scene[SCENE_TOPIC]["visible"], true);

    let mut panels = Vec::new();
    leaves(&layout["layout"], &mut panels);
    let configured = layout["configById"].as_object().unwrap();
    assert_eq!(panels.len(), configured.len());
    for p in panels {
        assert!(configured.contains_key(p), "panel {p} has no config");
    }
}
