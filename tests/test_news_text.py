"""News-grade text normalisation, class by class (issue 38): at least ten cases a class,
written from how newsreaders and style guides say them (AP style's readings, the classes
of Sproat and Jaitly's text normalisation data), not from the code's output. A case is
(text, what is said); pauses are not words."""

import pytest

from snhc_gl.speech.front_ends import front_end
from snhc_gl.speech.languages import US_ENGLISH
from snhc_gl.ttp import words_of
from snhc_gl.ttp.semiotic import CLASSES


def spoken(text):
    tokens = front_end(US_ENGLISH).transcribe(text, US_ENGLISH)  # plain text or SSML
    return " ".join(w.text.lower() for w in words_of(tokens))


CASES = {
    "date": [
        ("12/25/2023", "december twenty fifth twenty twenty three"),
        ("2024-01-02", "january second twenty twenty four"),
        ("Jan. 5, 1984", "january fifth nineteen eighty four"),
        ("January 5, 1984", "january fifth nineteen eighty four"),
        ("on 5 January 1984", "on the fifth of january nineteen eighty four"),
        ("Dec. 25", "december twenty fifth"),
        ("1/2/2020", "january second twenty twenty"),
        ("2019-12-31", "december thirty first twenty nineteen"),
        ("July 4th, 1776", "july fourth seventeen seventy six"),
        ("the 1st of May", "the first of may"),
        ("Sept. 11, 2001", "september eleventh two thousand one"),
        ("on March 3", "on march third"),
        ("by 12/25", "by december twenty fifth"),
    ],
    "time": [
        ("3:30 pm", "three thirty p m"),
        ("at 14:05", "at fourteen oh five"),
        ("9 a.m. today", "nine a m today"),
        ("9am", "nine a m"),
        ("12:00", "twelve o'clock"),
        ("7:00 p.m. tonight", "seven p m tonight"),
        ("10:45 PM", "ten forty five p m"),
        ("6:15am", "six fifteen a m"),
        ("8 pm", "eight p m"),
        ("at 18:00", "at eighteen hundred"),
        ("11:05", "eleven oh five"),
    ],
    "telephone": [
        ("555-1234", "five five five one two three four"),
        ("(212) 555-1234", "two one two five five five one two three four"),
        ("212-555-1234", "two one two five five five one two three four"),
        ("1-800-555-0199", "one eight hundred five five five oh one nine nine"),
        ("+1 212 555 1234", "plus one two one two five five five one two three four"),
        ("555.123.4567", "five five five one two three four five six seven"),
        ("call 911-4000", "call nine one one four oh oh oh"),
        ("(415) 555-0100", "four one five five five five oh one oh oh"),
        ("+44 20 7946 0958", "plus four four two oh seven nine four six oh nine five eight"),
        ("867-5309", "eight six seven five three oh nine"),
    ],
    "money": [
        ("$4.50", "four dollars and fifty cents"),
        ("$1.2 million", "one point two million dollars"),
        ("\u20ac20", "twenty euros"),
        ("\u00a33.99", "three pounds and ninety nine pence"),
        ("$5", "five dollars"),
        ("$0.25", "twenty five cents"),
        ("$1,000", "one thousand dollars"),
        ("$3bn", "three billion dollars"),
        ("$2.5m", "two point five million dollars"),
        ("\u00a5500", "five hundred yen"),
        ("50\u00a2", "fifty cents"),
        ("$1", "one dollar"),
    ],
    "measure": [
        ("5 km", "five kilometers"),
        ("72\u00b0F", "seventy two degrees fahrenheit"),
        ("-5\u00b0C", "minus five degrees celsius"),
        ("60 mph", "sixty miles per hour"),
        ("1 kg", "one kilogram"),
        ("3x", "three times"),
        ("10 ft", "ten feet"),
        ("2.5 cm", "two point five centimeters"),
        ("16 GB", "sixteen gigabytes"),
        ("100 kWh", "one hundred kilowatt hours"),
        ("40 km/h", "forty kilometers per hour"),
        ("5 lbs", "five pounds"),
        ("45%", "forty five percent"),
        ("3.5%", "three point five percent"),
        ("-2%", "minus two percent"),
        ("90\u00b0", "ninety degrees"),
    ],
    "fraction": [
        ("1/2", "one half"),
        ("3/4", "three quarters"),
        ("2/3", "two thirds"),
        ("1/3", "one third"),
        ("5/8", "five eighths"),
        ("1 1/2", "one and a half"),
        ("7/16", "seven sixteenths"),
        ("\u00bd", "one half"),
        ("2\u00be", "two and three quarters"),
        ("1/4", "one quarter"),
        ("open 24/7", "open twenty four seven"),
    ],
    "decade": [
        ("the '90s", "the nineties"),
        ("the 1970s", "the nineteen seventies"),
        ("the 1800s", "the eighteen hundreds"),
        ("the 2000s", "the two thousands"),
        ("the 80s", "the eighties"),
        ("the '60s", "the sixties"),
        ("the 1920s", "the nineteen twenties"),
        ("the 1990's", "the nineteen nineties"),
        ("the 1650s", "the sixteen fifties"),
        ("the 1900s", "the nineteen hundreds"),
    ],
    "ordinal": [
        ("1st", "first"), ("2nd", "second"), ("3rd", "third"), ("22nd", "twenty second"),
        ("the 21st century", "the twenty first century"), ("100th", "one hundredth"),
        ("1,000th", "one thousandth"), ("40th", "fortieth"), ("12th", "twelfth"),
        ("the 103rd", "the one hundred third"),
    ],
    "cardinal": [
        ("7", "seven"), ("1,250", "one thousand two hundred fifty"),
        ("12,345,678", "twelve million three hundred forty five thousand six hundred "
                       "seventy eight"),
        ("1000000", "one million"), ("10,000", "ten thousand"), ("-5", "minus five"),
        ("\u22123", "minus three"), ("2.5 million", "two point five million"),
        ("3.14", "three point one four"), (".5", "point five"),
        ("12.05", "twelve point zero five"), ("-0.75", "minus zero point seven five"),
    ],
    "year": [
        ("1999", "nineteen ninety nine"), ("in 2024", "in twenty twenty four"),
        ("2000", "two thousand"), ("1066", "ten sixty six"), ("1905", "nineteen oh five"),
        ("2010", "twenty ten"), ("2008", "two thousand eight"), ("1800", "eighteen hundred"),
        ("May 2020", "may twenty twenty"), ("in 1776", "in seventeen seventy six"),
    ],
    "range": [
        ("10-15", "ten to fifteen"), ("1990-1995", "nineteen ninety to nineteen ninety five"),
        ("pages 5-10", "pages five to ten"), ("won 3-2", "won three to two"),
        ("9-5", "nine to five"), ("2020-21", "twenty twenty to twenty one"),
        ("ages 18-24", "ages eighteen to twenty four"),
        ("beat them 24-17", "beat them twenty four to seventeen"),
        ("10\u201315", "ten to fifteen"), ("50-60%", "fifty to sixty percent"),
    ],
    "abbreviation": [
        ("Dr. Smith", "doctor smith"), ("Elm St.", "elm street"),
        ("St. Louis", "saint louis"), ("Mr. and Mrs. Jones", "mister and missus jones"),
        ("No. 5", "number five"), ("Main St. and 5th Ave.",
                                   "main street and fifth avenue"),
        ("Mt. Everest", "mount everest"), ("Gen. Smith", "general smith"),
        ("Sunset Blvd.", "sunset boulevard"), ("Col. Brown", "colonel brown"),
        ("Rev. King", "reverend king"), ("Oak Dr.", "oak drive"),
    ],
    "roman": [
        ("Henry VIII", "henry the eighth"), ("World War II", "world war two"),
        ("chapter IV", "chapter four"), ("Louis XIV", "louis the fourteenth"),
        ("Elizabeth II", "elizabeth the second"), ("Part III", "part three"),
        ("Super Bowl LVIII", "super bowl fifty eight"),
        ("John Smith III", "john smith the third"), ("World War I", "world war one"),
        ("Pope John XXIII", "pope john the twenty third"),
        ("I think so", "i think so"), ("Washington DC", "washington d c"),
    ],
    "electronic": [
        ("example.com", "example dot com"),
        ("www.example.com", "w w w dot example dot com"),
        ("https://example.org/news", "example dot org slash news"),
        ("bob.smith@mail.com", "bob dot smith at mail dot com"),
        ("news.bbc.co.uk", "news dot b b c dot co dot u k"),
        ("visit nasa.gov", "visit nasa dot gov"),
        ("info@city.gov", "info at city dot gov"),
        ("wikipedia.org", "wikipedia dot org"),
        ("go to cnn.com/live", "go to c n n dot com slash live"),
        ("jane_doe@example.net", "jane underscore doe at example dot net"),
    ],
    "acronym": [
        ("FBI", "f b i"), ("NASA", "nasa"), ("NATO", "nato"), ("the BBC", "the b b c"),
        ("UNESCO", "unesco"), ("the CEO", "the c e o"), ("the US", "the u s"),
        ("the WHO", "the w h o"), ("AIDS", "aids"), ("the NFL", "the n f l"),
        ("the UK", "the u k"), ("HIV", "h i v"),
    ],
    "address": [
        ("1600 Pennsylvania Avenue", "sixteen hundred pennsylvania avenue"),
        ("10 Downing Street", "ten downing street"),
        ("221 Baker Street", "two twenty one baker street"),
        ("4059 Mt Lee Dr", "forty fifty nine mount lee drive"),
        ("350 Fifth Avenue", "three fifty fifth avenue"),
        ("123 Main St.", "one twenty three main street"),
        ("1 Infinite Loop Way", "one infinite loop way"),
        ("742 Evergreen Terrace", "seven forty two evergreen terrace"),
        ("1060 West Addison Street", "ten sixty west addison street"),
        ("405 Lexington Ave", "four oh five lexington avenue"),
    ],
}


@pytest.mark.parametrize("text,said", [case for cases in CASES.values() for case in cases],
                         ids=[f"{k}:{t}" for k, cases in CASES.items() for t, _ in cases])
def test_reads_as_a_newsreader_would(text, said):
    assert spoken(text) == said


def test_every_class_has_at_least_ten_cases():
    assert all(len(cases) >= 10 for cases in CASES.values())
    assert {c.name for c in CLASSES} - {"cardinal"} <= set(CASES)


SAY_AS = [
    ('<say-as interpret-as="date">12/25/2023</say-as>',
     "december twenty fifth twenty twenty three"),
    ('<say-as interpret-as="date" format="dmy">25/12/2023</say-as>',
     "december twenty fifth twenty twenty three"),
    ('<say-as interpret-as="date" format="ymd">2023-12-25</say-as>',
     "december twenty fifth twenty twenty three"),
    ('<say-as interpret-as="time">3:30pm</say-as>', "three thirty p m"),
    ('<say-as interpret-as="telephone">555-1234</say-as>', "five five five one two three four"),
    ('<say-as interpret-as="currency">$4.50</say-as>', "four dollars and fifty cents"),
    ('<say-as interpret-as="ordinal">3</say-as>', "third"),
    ('<say-as interpret-as="cardinal">1,250</say-as>', "one thousand two hundred fifty"),
    ('<say-as interpret-as="fraction">3/4</say-as>', "three quarters"),
    ('<say-as interpret-as="unit">5 km</say-as>', "five kilometers"),
    ('<say-as interpret-as="address">1600 Pennsylvania Avenue</say-as>',
     "sixteen hundred pennsylvania avenue"),
    ('<say-as interpret-as="characters">abc</say-as>', "a b c"),
    ('<say-as interpret-as="digits">2024</say-as>', "two zero two four"),
    ('<say-as interpret-as="verbatim">NASA</say-as>', "nasa"),
]


@pytest.mark.parametrize("ssml,said", SAY_AS)
def test_ssml_say_as_reads_its_class(ssml, said):
    assert spoken(f"<speak>It is {ssml}.</speak>") == f"it is {said}"


def test_a_say_as_that_is_not_its_class_is_read_as_text_with_a_warning(caplog):
    assert spoken('<speak><say-as interpret-as="date">tomorrow</say-as></speak>') == \
        "tomorrow"
    assert "say-as date" in caplog.text


@pytest.mark.parametrize("text,lang,named", [
    ("Le chat est sur la table et il dort dans le soleil.", "en-us", "--lang fr"),
    ("Der Hund ist nicht mit dem Ball auf der Wiese.", "en-us", "--lang de"),
    ("El perro de la casa es muy grande y no come.", "en-us", "--lang es"),
    ("Привет, как у тебя дела сегодня?", "en-us", "--lang ru"),
    ("The weather is fine and the sun is out in the park.", "fr", "--lang en-us"),
])
def test_a_text_plainly_in_another_language_gets_one_warning(caplog, text, lang, named):
    from snhc_gl.speech import languages
    language = languages.find(lang)
    try:
        front_end(language).transcribe(text, language)
    except Exception:  # (US English cannot speak Cyrillic: the warning came first)
        pass
    said = [r.getMessage() for r in caplog.records if "looks like" in r.getMessage()]
    assert len(said) == 1 and named in said[0], said


@pytest.mark.parametrize("text", [
    "The chef made a croissant and a crème brûlée for the café.",
    "Bob met my mom at the pub.", "Los Angeles and San Francisco are in California.",
    "He said adieu, then left for the day.",
])
def test_english_with_foreign_words_gets_no_warning(caplog, text):
    spoken(text)
    assert not [r for r in caplog.records if "looks like" in r.getMessage()]
