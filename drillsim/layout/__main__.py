"""`python -m drillsim.layout`: rewrite the generated layout section of docs/glossary.md."""

from drillsim.layout.glossary import GLOSSARY, update

if __name__ == "__main__":
    print(f"{GLOSSARY}: {'updated' if update() else 'already up to date'}")
