use super::*;

struct Empty;
impl Host for Empty {
    fn lookup(&mut self, name: &str) -> Result<Option<Value>, String> {
        Ok(match name {
            "xyz" => Some(Value::str("-0.075 0 0.06")),
            "others" => Some(Value::list(vec![Value::Int(1), Value::Int(2)])),
            _ => None,
        })
    }
    fn xacro_call(&mut self, name: &str, _: Vec<Value>) -> Result<Value, String> {
        Err(format!("xacro.{name} unavailable"))
    }
}

fn show(source: &str) -> String {
    match eval(source, &mut Empty) {
        Ok(v) => v.repr(),
        Err(e) => format!("error: {e}"),
    }
}

#[test]
fn python_semantics() {
    for (source, expected) in [
        ("1 + 2 * 3", "7"),
        ("7 / 2", "3.5"),
        ("-7 // 2", "-4"),
        ("-7 % 3", "2"),
        ("2 ** 10", "1024"),
        ("2 ** -1", "0.5"),
        ("-pi/2", "-1.5707963267948966"),
        ("pi/2.0 if 'x' in 'z' else 0", "0"),
        ("xyz.split(' ')[1]", "'0'"),
        ("float(xyz.split(' ')[0]) + 0.1", "0.02500000000000001"),
        (
            "['panda_link{}'.format(i) for i in python.range(3)]",
            "['panda_link0', 'panda_link1', 'panda_link2']",
        ),
        (
            "[a * b for a in [1, 2] for b in [10, 20] if a * b != 40]",
            "[10, 20, 20]",
        ),
        ("1 < 2 < 3", "True"),
        ("1 < 3 < 2", "False"),
        ("not []", "True"),
        ("[] or 'x'", "'x'"),
        ("'ab' 'cd'", "'abcd'"),
        ("{'a': 1, 'b': [2]}['b'][0]", "2"),
        ("len('abc') + max(1, 5, 3)", "8"),
        ("round(2.675, 2)", "2.67"),
        ("round(2.5)", "2"),
        ("int('12') + int(3.9)", "15"),
        ("str(0.1) + str(True)", "'0.1True'"),
        ("sqrt(16.0) + cos(0)", "5.0"),
        ("radians(180) == pi", "True"),
        ("'%s-%d' % ('a', 3)", "'a-3'"),
        ("'{0}/{1:.2f}'.format('x', 1.234)", "'x/1.23'"),
        ("[1, 2, 3][::-1]", "[3, 2, 1]"),
        ("'abcdef'[1:4]", "'bcd'"),
        ("list(others) + [3]", "[1, 2, 3]"),
        ("1 if None is None else 2", "1"),
        ("lambda x: x", "error: lambda expressions are not supported"),
        (
            "undefined_name",
            "error: name 'undefined_name' is not defined",
        ),
        ("1 / 0", "error: division by zero"),
        (
            "{1, 2}",
            "error: set literals and dict comprehensions are not supported",
        ),
        (
            "sum(x for x in others)",
            "error: generator expressions are not supported; use a list comprehension [...]",
        ),
    ] {
        assert_eq!(show(source), expected, "{source}");
    }
}

#[test]
fn lists_are_shared_by_reference() {
    struct Shared(Value);
    impl Host for Shared {
        fn lookup(&mut self, name: &str) -> Result<Option<Value>, String> {
            Ok((name == "others").then(|| self.0.clone()))
        }
        fn xacro_call(&mut self, _: &str, _: Vec<Value>) -> Result<Value, String> {
            unreachable!()
        }
    }
    let mut host = Shared(Value::list(vec![Value::Int(1), Value::Int(2)]));
    assert_eq!(eval("others.pop(0)", &mut host).unwrap().repr(), "1");
    assert_eq!(eval("others", &mut host).unwrap().repr(), "[2]");
}
