use super::macros::parse_param;
use super::*;

#[test]
fn macro_parameters_parse_as_python_xacro_does() {
    let (name, default, rest) =
        parse_param("prefix=${arm_id}_ rpy:='0 0 0' **blocks gazebo:=false").unwrap();
    assert_eq!(
        (name.as_str(), default),
        ("prefix", Some((false, Some("${arm_id}_".into()))))
    );
    let (name, default, rest) = parse_param(&rest).unwrap();
    assert_eq!(
        (name.as_str(), default),
        ("rpy", Some((false, Some("'0 0 0'".into()))))
    );
    let (name, default, rest) = parse_param(&rest).unwrap();
    assert_eq!((name.as_str(), default), ("**blocks", None));
    let (name, default, rest) = parse_param(&rest).unwrap();
    assert_eq!(
        (name.as_str(), default),
        ("gazebo", Some((false, Some("false".into()))))
    );
    assert!(rest.trim().is_empty());
    let (name, default, _) = parse_param("link:=^ others:=^|${[]}").unwrap();
    assert_eq!((name.as_str(), default), ("link", Some((true, None))));
    let (_, default, _) = parse_param("others:=^|${[]}").unwrap();
    assert_eq!(parse_param("others:( x").unwrap().0, "others:(");
    assert_eq!(default, Some((true, Some("${[]}".into()))));
}

#[test]
fn literals_become_numbers_and_booleans() {
    assert!(matches!(literal(Value::str("0.03")), Value::Float(f) if f == 0.03));
    assert!(matches!(literal(Value::str("7")), Value::Int(7)));
    assert!(matches!(literal(Value::str("false")), Value::Bool(false)));
    assert!(matches!(literal(Value::str("'0 0 0'")), Value::Str(s) if s.as_ref() == "0 0 0"));
    assert!(matches!(literal(Value::str("1_000")), Value::Str(_)));
    assert!(matches!(literal(Value::str("panda")), Value::Str(_)));
}
