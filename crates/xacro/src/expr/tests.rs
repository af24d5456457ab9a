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

/// `%` and `str.format` as Python formats them: each expected value is what Python 3.11
/// printed for the expression (`'%05d' % 3` gave `3` before flags and fill were read).
#[test]
fn string_formatting_matches_python() {
    for (source, expected) in [
        ("'%05d' % 3", "'00003'"),
        ("'%5d' % 3", "'    3'"),
        ("'%-5d|' % 3", "'3    |'"),
        ("'%+d' % 3", "'+3'"),
        ("'% d' % 3", "' 3'"),
        ("'%05d' % -3", "'-0003'"),
        ("'%.3d' % 7", "'007'"),
        ("'%x' % 255", "'ff'"),
        ("'%X' % 255", "'FF'"),
        ("'%o' % 8", "'10'"),
        ("'%5.2f' % 3.14159", "' 3.14'"),
        ("'%-8.3f|' % 2.5", "'2.500   |'"),
        ("'%08.3f' % -2.5", "'-002.500'"),
        ("'%+.1f' % 2.25", "'+2.2'"),
        ("'%e' % 12345.678", "'1.234568e+04'"),
        ("'%.2E' % 0.000123", "'1.23E-04'"),
        ("'%g' % 0.0001", "'0.0001'"),
        ("'%g' % 1234567.0", "'1.23457e+06'"),
        ("'%g' % 100000.0", "'100000'"),
        ("'%g' % 1e-5", "'1e-05'"),
        ("'%.3g' % 3.14159", "'3.14'"),
        ("'%G' % 1e-10", "'1E-10'"),
        ("'%5s|' % 'ab'", "'   ab|'"),
        ("'%-5s|' % 'ab'", "'ab   |'"),
        ("'%.2s' % 'abcdef'", "'ab'"),
        ("'%r' % 'a'", "\"'a'\""),
        ("'%d' % 3.9", "'3'"),
        ("'%d%%' % 50", "'50%'"),
        ("'%s-%s' % (1, 2.5)", "'1-2.5'"),
        ("'%i' % -7", "'-7'"),
        ("'{:05d}'.format(3)", "'00003'"),
        ("'{:>6}'.format('ab')", "'    ab'"),
        ("'{:<6}|'.format('ab')", "'ab    |'"),
        ("'{:^7}|'.format('ab')", "'  ab   |'"),
        ("'{:*^7}'.format('ab')", "'**ab***'"),
        ("'{:+.2f}'.format(3.14159)", "'+3.14'"),
        ("'{:08.3f}'.format(-3.14159)", "'-003.142'"),
        ("'{:.3}'.format(1.0)", "'1.0'"),
        ("'{:.3}'.format(3.14159)", "'3.14'"),
        ("'{:g}'.format(0.00001234)", "'1.234e-05'"),
        ("'{:.2%}'.format(0.256)", "'25.60%'"),
        ("'{:x}'.format(255)", "'ff'"),
        ("'{:#>5d}'.format(42)", "'###42'"),
        ("'{:=+6d}'.format(42)", "'+   42'"),
        ("'{:e}'.format(0.0)", "'0.000000e+00'"),
        ("'{:.0f}'.format(2.5)", "'2'"),
        ("'{:10.4f}|'.format(3.14159)", "'    3.1416|'"),
        ("'{:d}'.format(-12)", "'-12'"),
        ("'{: d}'.format(5)", "' 5'"),
        ("'{:.1e}'.format(-1234.5)", "'-1.2e+03'"),
        ("'{:G}'.format(1e20)", "'1E+20'"),
        ("'{}'.format(1e16)", "'1e+16'"),
        ("'%.0f' % 0.5", "'0'"),
        ("'%.0f' % 1.5", "'2'"),
        ("'%10.3e|' % 1234.5", "' 1.234e+03|'"),
        ("'%.1f' % 0.05", "'0.1'"),
        ("'%.2f' % 1.005", "'1.00'"),
        ("'{:.1f}'.format(0.25)", "'0.2'"),
        ("'%5.1f%%' % 12.34", "' 12.3%'"),
        ("'%-+6d|' % 5", "'+5    |'"),
        ("'%06.2f' % 3.14159", "'003.14'"),
        ("'{:.2f}'.format(1)", "'1.00'"),
        ("'%s' % [1, 2]", "'[1, 2]'"),
        ("'%.3s|%-4s|' % ('xyz12', 'a')", "'xyz|a   |'"),
    ] {
        assert_eq!(show(source), expected, "{source}");
    }
    for (source, says) in [
        ("'%05.2d' % 'a'", "a number is required"),
        ("'{:d}'.format(2.5)", "does not apply to float"),
        ("'%2000d' % 1", "above 1000"),
        ("'{:.5000f}'.format(1.0)", "above 1000"),
        ("'{:q}'.format(1)", "not supported"),
        ("'%d' % float('nan')", "cannot convert"),
        ("'%y' % 1", "not supported"),
    ] {
        let got = show(source);
        assert!(got.contains(says), "{source}: {got}");
    }
}
